# Shipped defaults of the `recorder` node (docs/recording.md). The orchestrator overlays the
# scenario's section and sets output_dir, bag_name, clock and provenance for each run.
recorder:
  ros__parameters:
    clock: realtime
    output_dir: bags                  # the bag directory is output_dir/bag_name
    bag_name: ""                      # empty: exo_pantoe_<UTC timestamp>
    topics: ["/exo", "/joint_states", "/diagnostics"]  # each records itself and everything below
    compression: lz4                  # none | zstd | lz4 (MCAP chunk compression)
    chunk_size: 1048576               # bytes; at most one chunk is lost on SIGKILL
    log_time: header                  # header: MCAP log time = header stamp; receive: wall clock
    discovery_period: 0.5             # s between looks for new topics
