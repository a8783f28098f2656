//! Procedural textures against values read from Cycles renders.
