"""The small layer every node uses: QoS, parameters, counting publishers, lifecycle, main().

Import the submodules directly (`from exo_pantoe_control.common import params`): `params`,
`errors`, `clock` and `topics` are pure; `qos`, `publish`, `lifecycle` and `node_main` need rclpy.
"""
