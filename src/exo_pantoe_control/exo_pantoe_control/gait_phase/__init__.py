"""gait_phase."""
