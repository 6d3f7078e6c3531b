"""System identification: multistep training signals, ARX least squares and order search, damping estimates."""
