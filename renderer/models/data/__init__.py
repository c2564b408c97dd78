"""Model files shipped with the renderer (see PROVENANCE.md); a package so that they install."""
