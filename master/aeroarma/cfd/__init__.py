"""The Euler solver of cfd_core: its binding (solver), meshes (gmsh), steady iterations, unsteady dual time stepping."""
