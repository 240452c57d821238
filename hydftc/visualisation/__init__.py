"""Figures and the 3-D replay of runs.

Owns the paper's figures (`plots`) and the meshcat replay (`replay`, its meshes and its local
server). Draws a `Trace` with its config and robot; may import the layers up to `analysis`.
"""
