"""Spot the cow (Keenan Crane, CC0); a package so that the files install."""
