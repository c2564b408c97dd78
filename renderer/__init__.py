"""moderngl offscreen X-Toon renderer (being written)."""
