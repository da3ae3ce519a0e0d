"""Geometry: the region graph (faces, labels, adjacency) and real paths for moves."""
