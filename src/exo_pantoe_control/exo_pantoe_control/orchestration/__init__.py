"""Launch-free orchestration: scenarios, node processes, lifecycle bring-up, fast mode."""
