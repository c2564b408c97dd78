"""tonekit: tone-detail textures, X-Toon rendering and stylisation analysis."""

__version__ = "0.3.0"
