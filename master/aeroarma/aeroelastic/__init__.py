"""The aeroelastic system: the coupled matrices (G_sa), the paper's procedure, sweeps and flutter searches."""
