"""The PNG plots of each command's results."""
