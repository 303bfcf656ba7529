//! OpenFOAM case reader.
