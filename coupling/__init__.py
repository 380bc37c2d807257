"""Interface between the OpenFOAM far field and the SPH near field (coupling.h5)."""
