"""Magnetorquer control laws (B-dot detumbling) and the controller node."""
