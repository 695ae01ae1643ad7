"""MJCF models: one folder per agent type, and the arena. Shipped as package data."""
