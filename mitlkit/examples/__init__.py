"""Bundled example scenarios, WTSs and timed words (package data)."""
