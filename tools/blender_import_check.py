# Imports a garment file into Blender the way a user does (File > Import > Wavefront (.obj) or
# glTF 2.0 with the importer's default options) and checks what the user should see: an object
# named "garment", upright (Blender is Z up) at a plausible height standing on the ground plane,
# smooth shaded (custom split normals from the file), a material with an image texture, and for a
# GLB the simulation topology restored by "Merge by Distance" (and by the _GARMENT_VERTEX
# attribute where the importer keeps it: Blender 3.6 and later).
#
#   blender -b --factory-startup --python-exit-code 1 --python tools/blender_import_check.py -- \
#       FILE.obj|FILE.glb [--min-height 0.45] [--max-height 1.0] [--pieces N]
#
# Prints one JSON line with the measurements; raises (exit code 1 with --python-exit-code 1) on
# the first check that fails. --pieces N: the number of pieces the welded garment has (as
# `garmentgen inspect` counts components); checked for the OBJ as imported and for the GLB after
# welding.
import argparse
import json
import os
import sys

import bmesh
import bpy


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="blender_import_check.py")
    p.add_argument("file")
    p.add_argument("--min-height", type=float, default=0.45)
    p.add_argument("--max-height", type=float, default=1.0)
    p.add_argument("--pieces", type=int, default=0)
    return p.parse_args(argv)


def fail(msg):
    raise SystemExit(f"blender_import_check: {msg}")


def pieces(mesh):
    """Connected components of the faces through shared edges."""
    bm = bmesh.new()
    bm.from_mesh(mesh)
    bm.faces.ensure_lookup_table()
    seen = set()
    count = 0
    for f in bm.faces:
        if f.index in seen:
            continue
        count += 1
        stack = [f]
        seen.add(f.index)
        while stack:
            g = stack.pop()
            for e in g.edges:
                for h in e.link_faces:
                    if h.index not in seen:
                        seen.add(h.index)
                        stack.append(h)
    bm.free()
    return count


def pieces_welded_by_attribute(mesh, name):
    """Components when the vertices with equal values of the integer point attribute are one."""
    attr = mesh.attributes.get(name)
    if attr is None or attr.domain != "POINT":
        return None
    key = [int(d.value) for d in attr.data]
    parent = {}

    def find(a):
        while parent.setdefault(a, a) != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for poly in mesh.polygons:
        vs = [key[v] for v in poly.vertices]
        for v in vs[1:]:
            ra, rb = find(vs[0]), find(v)
            if ra != rb:
                parent[ra] = rb
    return len({find(key[v]) for poly in mesh.polygons for v in poly.vertices})


def image_textures(obj):
    found = []
    for slot in obj.material_slots:
        mat = slot.material
        if mat is None or not mat.use_nodes:
            continue
        for node in mat.node_tree.nodes:
            if node.type == "TEX_IMAGE" and node.image is not None:
                found.append((mat.name, node.image.name, tuple(node.image.size)))
    return found


def main():
    args = parse_args()
    path = os.path.abspath(args.file)
    if not os.path.isfile(path):
        fail(f"{args.file}: no such file")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    ext = os.path.splitext(path)[1].lower()
    if ext == ".obj":
        bpy.ops.wm.obj_import(filepath=path)  # File > Import > Wavefront (.obj), Blender 3.2+
    elif ext in (".glb", ".gltf"):
        # Debian 12's Blender 3.4 ships a glTF importer that uses numpy.bool, which NumPy 1.24
        # (Debian 12's python3-numpy) no longer has: every glTF import fails with an
        # AttributeError. The alias restores it (docs/GENERATE.md gives users the same line).
        import numpy
        workaround = "bool" not in vars(numpy)
        if workaround:
            numpy.bool = numpy.bool_
        bpy.ops.import_scene.gltf(filepath=path)  # File > Import > glTF 2.0, default options
    else:
        fail(f"{args.file}: not an OBJ or glTF file")

    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    if len(meshes) != 1:
        fail(f"{args.file}: {len(meshes)} mesh objects imported, expected 1")
    obj = meshes[0]
    result = {"file": args.file, "object": obj.name}
    if ext != ".obj":
        result["numpy_bool_workaround"] = workaround
    if obj.name != "garment":
        fail(f"{args.file}: the object is named '{obj.name}', expected 'garment'")

    bpy.context.view_layer.update()
    world = [obj.matrix_world @ v.co for v in obj.data.vertices]
    lo = [min(p[i] for p in world) for i in range(3)]
    hi = [max(p[i] for p in world) for i in range(3)]
    size = [hi[i] - lo[i] for i in range(3)]
    result.update(size_xyz=size, min_z=lo[2])
    # Upright: the garment's height is Blender's Z (its depth, front to back, is the smallest side).
    if not (args.min_height <= size[2] <= args.max_height):
        fail(f"{args.file}: height along Z is {size[2]:.3f} m, expected {args.min_height}..{args.max_height} m")
    if not (size[1] < size[2] and size[1] < size[0]):
        fail(f"{args.file}: not upright: extent x {size[0]:.3f}, y {size[1]:.3f}, z {size[2]:.3f} m")
    if abs(lo[2]) > 1e-4:
        fail(f"{args.file}: lowest point at z = {lo[2]:.5f} m, expected on the ground plane z = 0")

    mesh = obj.data
    smooth = all(p.use_smooth for p in mesh.polygons)
    result.update(smooth=smooth, custom_normals=mesh.has_custom_normals)
    if not smooth:
        fail(f"{args.file}: {sum(not p.use_smooth for p in mesh.polygons)} faces are flat shaded")
    if not mesh.has_custom_normals:
        fail(f"{args.file}: the file's normals did not arrive as custom split normals")
    # The custom normals are unit length and continuous: no split normals differ at a welded vertex.
    mesh.calc_normals_split()
    split = {}
    for loop in mesh.loops:
        n = tuple(round(c, 4) for c in loop.normal)
        split.setdefault(loop.vertex_index, set()).add(n)
    sharp = sum(1 for s in split.values() if len(s) > 1)
    result["vertices_with_split_normals"] = sharp
    if sharp:
        fail(f"{args.file}: {sharp} vertices have more than one normal (shading seams)")

    textures = image_textures(obj)
    result["image_textures"] = textures
    if not textures:
        fail(f"{args.file}: no material with an image texture")
    if not any(s[0] > 0 and s[1] > 0 for _, _, s in textures):
        fail(f"{args.file}: the texture image did not load")

    result["pieces_as_imported"] = pieces(mesh)
    if ext == ".obj":
        if args.pieces and result["pieces_as_imported"] != args.pieces:
            fail(f"{args.file}: {result['pieces_as_imported']} pieces, expected {args.pieces}")
    else:
        # Blender's importer keeps custom vertex attributes only from 3.6 on: where it does, they
        # must weld the garment exactly; where not, Merge by Distance is the documented way.
        by_attribute = pieces_welded_by_attribute(mesh, "_GARMENT_VERTEX")
        result["pieces_welded_by_garment_vertex"] = by_attribute
        result["attributes"] = sorted(a.name for a in mesh.attributes)
        # The documented setting: Mesh > Clean Up > Merge by Distance, 0.0001 m.
        bm = bmesh.new()
        bm.from_mesh(mesh)
        before = len(bm.verts)
        bmesh.ops.remove_doubles(bm, verts=bm.verts, dist=0.0001)
        result["merged_vertices"] = before - len(bm.verts)
        bm.to_mesh(mesh)
        bm.free()
        mesh.update()
        result["pieces_after_merge_by_distance"] = pieces(mesh)
        if args.pieces:
            if by_attribute is not None and by_attribute != args.pieces:
                fail(f"{args.file}: {by_attribute} pieces welded by _GARMENT_VERTEX, expected {args.pieces}")
            if result["pieces_after_merge_by_distance"] != args.pieces:
                fail(f"{args.file}: {result['pieces_after_merge_by_distance']} pieces after Merge by Distance, "
                     f"expected {args.pieces}")
    print("blender_import_check: " + json.dumps(result), flush=True)


main()
