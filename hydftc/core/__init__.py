"""Foundations that every layer may use, and that import nothing else of hydftc.

Owns the exception hierarchy (`errors`), the schema of one configuration value and its
per-joint broadcast (`schema`), atomic file writes (`atomic`), worker processes (`workers`) and
the shipped robots and configs (`resources`).
"""
