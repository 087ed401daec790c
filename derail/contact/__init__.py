"""Wheel/rail contact: profiles and their shapes, contact geometry tables, Hertz, creep forces,
materials."""
