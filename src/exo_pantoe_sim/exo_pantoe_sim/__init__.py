"""exo_pantoe_sim."""
