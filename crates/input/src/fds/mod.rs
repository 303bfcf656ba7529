//! FDS readers: `.smv`, 3-D slices, SMOKE3D, Plot3D.
