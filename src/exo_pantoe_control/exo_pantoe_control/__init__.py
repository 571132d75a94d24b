"""exo_pantoe_control."""
