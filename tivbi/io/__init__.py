"""Output files: results (HDF5, JSON), ParaView series of the bridge and its displacements
(:mod:`tivbi.io.vtk`), figures (:mod:`tivbi.io.plots`) and pictures of a series (:mod:`tivbi.io.show`)."""
