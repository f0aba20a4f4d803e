# Blender's cloth solver on the same scene as `garmentgen simulate`, for the speed comparison in
# docs/PERFORMANCE.md. Run:
#   blender -b --factory-startup --python tools/blender_cloth_bench.py -- \
#       --garment G.obj --body B.obj [--frames 120] [--unit-scale 0.01] [--body-scale 1]
#       [--quality 5] [--no-body]
# Imports both OBJs (Y up; --unit-scale and --body-scale convert their units to metres), gives the garment a cloth
# modifier (quality = steps per frame, collision on, self-collision off as Blender's default) and
# the body a collision modifier, bakes frames 1..N at 24 fps and prints the bake time.
import argparse
import sys
import time

import bpy


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser()
    ap.add_argument("--garment", required=True)
    ap.add_argument("--body", required=True)
    ap.add_argument("--frames", type=int, default=120)
    ap.add_argument("--unit-scale", type=float, default=1.0, help="garment file unit in metres")
    ap.add_argument("--body-scale", type=float, default=None, help="body file unit (default: same)")
    ap.add_argument("--quality", type=int, default=5)
    ap.add_argument("--no-body", action="store_true")
    args = ap.parse_args(argv)

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = 24

    def load(path, scale):
        before = set(bpy.data.objects)
        bpy.ops.wm.obj_import(filepath=path, forward_axis="NEGATIVE_Z", up_axis="Y")
        obj = [o for o in bpy.data.objects if o not in before][0]
        obj.scale = (scale,) * 3
        bpy.context.view_layer.objects.active = obj
        obj.select_set(True)
        bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)
        obj.select_set(False)
        return obj

    garment = load(args.garment, args.unit_scale)
    if not args.no_body:
        body = load(args.body, args.unit_scale if args.body_scale is None else args.body_scale)
        body.modifiers.new("Collision", "COLLISION")
    cloth = garment.modifiers.new("Cloth", "CLOTH")
    cloth.settings.quality = args.quality
    cloth.collision_settings.use_collision = True
    cache = cloth.point_cache
    cache.frame_start = 1
    cache.frame_end = args.frames
    scene.frame_start = 1
    scene.frame_end = args.frames

    t0 = time.perf_counter()
    for f in range(1, args.frames + 1):
        scene.frame_set(f)
    dt = time.perf_counter() - t0
    n = len(garment.data.vertices)
    print(f"blender_cloth: {n} vertices, {args.frames} frames, quality {args.quality}, "
          f"body {'off' if args.no_body else 'on'}: {dt:.2f} s, {1000 * dt / args.frames:.1f} ms per frame")


main()
