import bpy
settings = bpy.context.scene.animrad
settings.tolerance = 0.005
settings.max_shots = 0
settings.samples = 16
settings.ambient = True
