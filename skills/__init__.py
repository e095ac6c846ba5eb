"""Skill leaves of the task trees (navigation, manipulation) and the algorithms behind them."""
