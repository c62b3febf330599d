"""Kubric-style gold videos rendered with Blender (``tracklabel kubric-render``).

scene.py describes a MOVi-like scene in closed form, geometry.py projects through its camera and
tracks.py derives point tracks and occlusion from that geometry and the rendered depth: all pure
numpy, tested without Blender. blender.py renders with bpy (the optional extra
``tracklabel[render]``) and is imported only by the command.
"""
