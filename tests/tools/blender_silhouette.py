# Renders the silhouette of a scene with Blender (an independent renderer) for the player's
# silhouette IoU test (tests/unit/player/silhouette_test.cc):
#
#   blender -b --factory-startup -P tests/tools/blender_silhouette.py -- \
#       IN OUT.png T WIDTH HEIGHT EX,EY,EZ,TX,TY,TZ[,UX,UY,UZ] [FOV_Y_DEGREES]
#
# IN is .gltf/.glb (Blender's glTF importer) or .dae (its COLLADA importer); T is the time in
# seconds (frame T * fps with a subframe); the camera is given in p25's convention (right-handed,
# Y up, as p25play --camera) and converted to Blender's Z-up world: (x, y, z) -> (x, -z, y),
# which is also what both importers do to Y-up files (and a Z_UP COLLADA file, which p25play
# turns to Y up, lands in the same place). The render is a binary mask: Workbench, flat white
# object on a black world, no anti-aliasing, Standard view transform
# (../shared/specs/render_capture.md §2).
import math
import sys

import numpy

# Debian's Blender 3.4.1 glTF importer uses numpy.bool, removed in numpy 1.24 (render_capture.md).
if not hasattr(numpy, "bool"):
    numpy.bool = bool

import bpy
import mathutils


def to_blender(v):
    return mathutils.Vector((v[0], -v[2], v[1]))


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    if len(argv) < 6:
        print("usage: ... -- IN OUT.png T WIDTH HEIGHT CAMERA [FOV]", file=sys.stderr)
        sys.exit(2)
    src, out, t, width, height, cam_text = argv[:6]
    fov = float(argv[6]) if len(argv) > 6 else 45.0
    t, width, height = float(t), int(width), int(height)
    c = [float(x) for x in cam_text.split(",")]
    eye, target = c[0:3], c[3:6]
    up = c[6:9] if len(c) >= 9 else [0.0, 1.0, 0.0]

    bpy.ops.wm.read_factory_settings(use_empty=True)
    low = src.lower()
    if low.endswith(".gltf") or low.endswith(".glb"):
        bpy.ops.import_scene.gltf(filepath=src)
    elif low.endswith(".dae"):
        bpy.ops.wm.collada_import(filepath=src, import_units=True)  # file units, as p25play
    else:
        print("unsupported input " + src, file=sys.stderr)
        sys.exit(2)
    scene = bpy.context.scene

    # Time: the glTF importer keys seconds * fps (24 by default) with no offset.
    fps = scene.render.fps / scene.render.fps_base
    f = t * fps
    scene.frame_set(int(math.floor(f)), subframe=f - math.floor(f))

    e, g, u = to_blender(eye), to_blender(target), to_blender(up)
    fwd = (g - e).normalized()
    right = fwd.cross(u).normalized()
    cup = right.cross(fwd)
    rot = mathutils.Matrix((right, cup, -fwd)).transposed()  # columns: camera X, Y, Z
    cam_data = bpy.data.cameras.new("p25cam")
    cam_data.lens_unit = "FOV"
    cam_data.sensor_fit = "VERTICAL"
    cam_data.angle_y = math.radians(fov)
    dist = (g - e).length
    cam_data.clip_start = dist * 1e-3
    cam_data.clip_end = dist * 1e3
    cam = bpy.data.objects.new("p25cam", cam_data)
    scene.collection.objects.link(cam)
    cam.matrix_world = mathutils.Matrix.Translation(e) @ rot.to_4x4()
    scene.camera = cam

    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.resolution_x = width
    scene.render.resolution_y = height
    scene.render.resolution_percentage = 100
    scene.render.pixel_aspect_x = scene.render.pixel_aspect_y = 1
    scene.render.dither_intensity = 0
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.film_transparent = False
    scene.display.render_aa = "OFF"
    scene.display.shading.light = "FLAT"
    scene.display.shading.color_type = "SINGLE"
    scene.display.shading.single_color = (1, 1, 1)
    scene.display.shading.show_xray = False
    scene.view_settings.view_transform = "Standard"
    if scene.world is None:
        scene.world = bpy.data.worlds.new("p25world")
    scene.world.color = (0, 0, 0)
    scene.render.filepath = out
    bpy.ops.render.render(write_still=True)


main()
