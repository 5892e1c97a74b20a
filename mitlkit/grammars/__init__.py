"""The MITL grammar, shipped as package data."""
