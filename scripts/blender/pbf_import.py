# pbf output folder -> Blender scene, ready to play. Blender 3.4 or later.
#
# As a script:   blender --python scripts/blender/pbf_import.py -- OUTDIR
#                blender -b --python scripts/blender/pbf_import.py -- OUTDIR [--save FILE.blend]
#                        [--render FRAME PNG] [--size 640x360] [--samples 16]
#   (in the background it saves OUTDIR/<name>.blend unless --save says otherwise)
# As an add-on:  Edit > Preferences > Add-ons > Install... this file, enable "Import: pbf output
#                folder", then File > Import > pbf output folder.
#
# What it builds, under an empty "pbf" that turns pbf's y-up metres into Blender's z-up:
#   - the scene's frame range = pbf's frames (Blender frame f shows pbf frame f), fps = output.fps;
#   - "pbf volume": the VDB sequence surface/<name>.<FFFF>.vdb (velocity grid `vel` in m/s, where
#     written), hidden: it only feeds the surface;
#   - "pbf surface": Volume to Mesh of the level set `surface` at 0, with the material "pbf water"
#     (clear: Principled BSDF, transmission 1, IOR 1.333, roughness 0.02, a blue-green Volume
#     Absorption inside); or, when pbf wrote meshes (mesh/<name>.<FFFF>.ply), "pbf mesh" showing
#     them frame by frame;
#   - "pbf particles": a point cloud that shows, on each frame, particles/<name>.<FFFF>.ply, with
#     attributes velocity (m/s), speed, density and particle_id, as spheres of radius spacing / 2
#     (shown in the viewport, not rendered until its camera icon is turned on);
#   - "pbf whitewater", where pbf wrote whitewater/<name>.<FFFF>.ply: each frame's spray, foam and
#     bubbles as white spheres of radius spacing / 8 (spray and foam bright, bubbles faint), with
#     attributes type (0 spray, 1 foam, 2 bubble), age (s), velocity (m/s) and particle_id; rendered;
#   - the colliders, and the domain box as a wireframe;
#   - "pbf stage", the look of a first render: the domain drawn as a tank of white tiles (floor,
#     back and side walls; the front open to the camera) on a dark ground, a sun, a Nishita sky
#     world, a camera framing the tank; Cycles on the CPU, Filmic (Medium High Contrast). Hide or
#     delete the collection (and change the world) to light the scene your own way.
# Per-frame data sits in excluded "... frames" collections; a Geometry Nodes modifier picks the
# current frame's, so the saved .blend plays without this add-on.

import math
import os
import re
import sys

import bpy
import numpy as np
from mathutils import Vector

bl_info = {
    "name": "pbf output folder",
    "author": "pbf",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Import > pbf output folder",
    "description": "Loads a pbf simulation folder: surface, particles, colliders, domain",
    "category": "Import-Export",
}


# ------------------------------------------------------------------------------ scene.yaml

def _parse_flow(text):
    """A YAML flow value as pbf writes it: [a, b], {k: v}, numbers, true/false, plain words."""
    pos = 0

    def value():
        nonlocal pos
        while text[pos] == " ":
            pos += 1
        if text[pos] == "[":
            pos += 1
            items = []
            while True:
                while text[pos] == " ":
                    pos += 1
                if text[pos] == "]":
                    pos += 1
                    return items
                items.append(value())
                while text[pos] == " ":
                    pos += 1
                if text[pos] == ",":
                    pos += 1
        if text[pos] == "{":
            pos += 1
            items = {}
            while True:
                while text[pos] == " ":
                    pos += 1
                if text[pos] == "}":
                    pos += 1
                    return items
                colon = text.index(":", pos)
                key = text[pos:colon].strip()
                pos = colon + 1
                items[key] = value()
                while text[pos] == " ":
                    pos += 1
                if text[pos] == ",":
                    pos += 1
        end = pos
        while end < len(text) and text[end] not in ",]}":
            end += 1
        word = text[pos:end].strip()
        pos = end
        return _scalar(word)

    return value()


def _scalar(word):
    if word in ("true", "True"):
        return True
    if word in ("false", "False"):
        return False
    try:
        return int(word)
    except ValueError:
        pass
    try:
        return float(word)
    except ValueError:
        return word.strip("\"'")


def _parse_block(lines, start, indent):
    """Block maps and sequences of the resolved scene.yaml (yaml-cpp's emitter layout)."""
    result = None
    i = start
    while i < len(lines):
        raw = lines[i]
        depth = len(raw) - len(raw.lstrip(" "))
        if depth < indent:
            break
        body = raw.strip()
        if body.startswith("- "):
            if result is None:
                result = []
            item_text = body[2:]
            if item_text[:1] in "{[":  # "- {time: 0, ...}": a flow item
                result.append(_parse_flow(item_text))
                i += 1
                continue
            # "- key: value" opens a map item whose further keys are indented by 2 more.
            sub = [" " * (depth + 2) + item_text] + []
            j = i + 1
            while j < len(lines) and len(lines[j]) - len(lines[j].lstrip(" ")) > depth:
                sub.append(lines[j])
                j += 1
            item, _ = _parse_block(sub, 0, depth + 2)
            result.append(item if item is not None else _parse_flow(item_text))
            i = j
            continue
        key, _, rest = body.partition(":")
        if result is None:
            result = {}
        rest = rest.strip()
        if rest:
            result[key.strip()] = _parse_flow(rest)
            i += 1
        else:
            value, i = _parse_block(lines, i + 1, depth + 1)
            result[key.strip()] = value
    return result, i


def read_scene(folder):
    """DIR/scene.yaml as dicts and lists (PyYAML when Blender's Python has it)."""
    path = os.path.join(folder, "scene.yaml")
    if not os.path.isfile(path):
        raise RuntimeError(path + ": not found (pick an output folder of `pbf run`)")
    with open(path, encoding="utf-8") as f:
        text = f.read()
    try:
        import yaml
        return yaml.safe_load(text)
    except ImportError:  # Blender's own builds bundle no PyYAML
        return parse_resolved_scene(text)


def parse_resolved_scene(text):
    """The resolved scene.yaml pbf writes (block maps and sequences, flow values), without PyYAML."""
    lines = [l.split(" #", 1)[0].rstrip() for l in text.splitlines()]
    lines = [l for l in lines if l.strip() and not l.lstrip().startswith("#") and l.strip() != "---"]
    scene, _ = _parse_block(lines, 0, 0)
    return scene


# ------------------------------------------------------------------------------ files

def frames_in(folder, name, ext):
    """{frame: path} of <name>.<digits>.<ext> in folder."""
    pattern = re.compile(re.escape(name) + r"\.(\d{4,})\." + re.escape(ext) + "$")
    found = {}
    if os.path.isdir(folder):
        for entry in os.listdir(folder):
            m = pattern.match(entry)
            if m:
                found[int(m.group(1))] = os.path.join(folder, entry)
    return dict(sorted(found.items()))


PLY_PROPERTIES = [("float", "x"), ("float", "y"), ("float", "z"), ("float", "vx"), ("float", "vy"),
                  ("float", "vz"), ("float", "density"), ("uint", "id")]
WHITEWATER_PLY_PROPERTIES = [("float", "x"), ("float", "y"), ("float", "z"), ("float", "vx"), ("float", "vy"),
                             ("float", "vz"), ("uchar", "type"), ("float", "age"), ("uint", "id")]
WHITEWATER_TYPES = ("spray", "foam", "bubble")  # the values 0, 1, 2 of `type`


def read_ply_records(path, properties, what, record):
    """The vertices of a binary little-endian PLY whose vertex properties are exactly properties."""
    with open(path, "rb") as f:
        if f.readline() != b"ply\n":
            raise RuntimeError(path + ": not a PLY file")
        found, count = [], None
        while True:
            line = f.readline()
            if not line:
                raise RuntimeError(path + ": truncated PLY header")
            words = line.decode("ascii").split()
            if words == ["end_header"]:
                break
            if words[:1] == ["format"] and words[1:] != ["binary_little_endian", "1.0"]:
                raise RuntimeError(path + ": expected a binary little-endian PLY")
            if words[:2] == ["element", "vertex"]:
                count = int(words[2])
            if words[:1] == ["property"]:
                found.append((words[1], words[2]))
        if found != properties or count is None:
            raise RuntimeError(path + ": not a pbf %s PLY (%s)" % (what, " ".join(n for _, n in properties)))
        data = np.fromfile(f, dtype=record, count=count)
        if len(data) != count:
            raise RuntimeError(path + ": truncated: %d points announced, %d present" % (count, len(data)))
    return data


def read_particles_ply(path):
    """pbf's particle PLY -> (positions n x 3, velocities n x 3, density n, id n), numpy."""
    record = np.dtype([("p", "<f4", 3), ("v", "<f4", 3), ("density", "<f4"), ("id", "<u4")])
    data = read_ply_records(path, PLY_PROPERTIES, "particle", record)
    return tuple(np.ascontiguousarray(data[k]) for k in ("p", "v", "density", "id"))


def read_whitewater_ply(path):
    """pbf's whitewater PLY -> (positions n x 3, velocities n x 3, type n (0 spray, 1 foam,
    2 bubble), age n (s), id n), numpy. A frame without whitewater has n = 0."""
    record = np.dtype([("p", "<f4", 3), ("v", "<f4", 3), ("type", "u1"), ("age", "<f4"), ("id", "<u4")])
    data = read_ply_records(path, WHITEWATER_PLY_PROPERTIES, "whitewater", record)
    return tuple(np.ascontiguousarray(data[k]) for k in ("p", "v", "type", "age", "id"))


# ------------------------------------------------------------------------------ helpers

def up_rotation(gravity):
    """Rotation taking pbf's up (against the strongest gravity component, +y by default) to +Z."""
    g = [float(c) for c in gravity]
    axis = max(range(3), key=lambda a: (abs(g[a]), a == 1))
    if g[axis] == 0:
        axis = 1
    up = Vector((0, 0, 0))
    up[axis] = -1.0 if g[axis] > 0 else 1.0
    return up.rotation_difference(Vector((0, 0, 1))).to_matrix().to_4x4()


def frame_sequence_group(name, frames_collection, first, material=None):
    """Geometry Nodes: the child of frames_collection for the current frame, realized.

    The collection holds one object per frame, first..first+count-1, in frame order; Collection
    Info separates them into instances and the one whose index is (scene frame - first) is kept.
    Outside the range nothing is shown. With a material, it is set on the result.
    """
    group = bpy.data.node_groups.new(name, "GeometryNodeTree")
    group.inputs.new("NodeSocketGeometry", "Geometry")
    group.outputs.new("NodeSocketGeometry", "Geometry")
    nodes, links = group.nodes, group.links
    out = nodes.new("NodeGroupOutput")
    info = nodes.new("GeometryNodeCollectionInfo")
    info.inputs["Collection"].default_value = frames_collection
    info.inputs["Separate Children"].default_value = True
    info.inputs["Reset Children"].default_value = True
    info.transform_space = "ORIGINAL"
    time = nodes.new("GeometryNodeInputSceneTime")
    offset = nodes.new("ShaderNodeMath")
    offset.operation = "SUBTRACT"
    offset.inputs[1].default_value = first
    index = nodes.new("GeometryNodeInputIndex")
    same = nodes.new("FunctionNodeCompare")
    same.data_type = "FLOAT"
    same.operation = "EQUAL"
    same.inputs["Epsilon"].default_value = 0.5
    keep = nodes.new("GeometryNodeSeparateGeometry")
    keep.domain = "INSTANCE"
    realize = nodes.new("GeometryNodeRealizeInstances")
    links.new(time.outputs["Frame"], offset.inputs[0])
    links.new(index.outputs["Index"], same.inputs["A"])
    links.new(offset.outputs[0], same.inputs["B"])
    links.new(info.outputs["Geometry"], keep.inputs["Geometry"])
    links.new(same.outputs["Result"], keep.inputs["Selection"])
    links.new(keep.outputs["Selection"], realize.inputs["Geometry"])
    last = realize.outputs["Geometry"]
    if material is not None:
        set_material = nodes.new("GeometryNodeSetMaterial")
        set_material.inputs["Material"].default_value = material
        links.new(last, set_material.inputs["Geometry"])
        last = set_material.outputs["Geometry"]
    links.new(last, out.inputs["Geometry"])
    return group


def translate_group(name, offset):
    """Geometry Nodes: the geometry moved by offset (object space)."""
    group = bpy.data.node_groups.new(name, "GeometryNodeTree")
    group.inputs.new("NodeSocketGeometry", "Geometry")
    group.outputs.new("NodeSocketGeometry", "Geometry")
    into, out = group.nodes.new("NodeGroupInput"), group.nodes.new("NodeGroupOutput")
    move = group.nodes.new("GeometryNodeTransform")
    move.inputs["Translation"].default_value = offset
    group.links.new(into.outputs["Geometry"], move.inputs["Geometry"])
    group.links.new(move.outputs["Geometry"], out.inputs["Geometry"])
    return group


def points_group(radius, material, name="pbf points"):
    """Geometry Nodes: vertices -> points of one radius (Cycles renders them as spheres)."""
    group = bpy.data.node_groups.new(name, "GeometryNodeTree")
    group.inputs.new("NodeSocketGeometry", "Geometry")
    group.outputs.new("NodeSocketGeometry", "Geometry")
    nodes, links = group.nodes, group.links
    into, out = nodes.new("NodeGroupInput"), nodes.new("NodeGroupOutput")
    to_points = nodes.new("GeometryNodeMeshToPoints")
    to_points.inputs["Radius"].default_value = radius
    set_material = nodes.new("GeometryNodeSetMaterial")
    set_material.inputs["Material"].default_value = material
    links.new(into.outputs["Geometry"], to_points.inputs["Mesh"])
    links.new(to_points.outputs["Points"], set_material.inputs["Geometry"])
    links.new(set_material.outputs["Geometry"], out.inputs["Geometry"])
    return group


def sequence_object(name, frames, make_data, parent, collection, material=None):
    """One object that shows, on each frame f, the data make_data(f) (frames: sorted list).

    The per-frame objects live in the excluded collection "<name> frames"; missing frames
    between the first and the last get an empty mesh, so that instance index = frame - first.
    Returns the object and {frame: per-frame object}.
    """
    frames_collection = new_collection(name + " frames", collection)
    first, last = frames[0], frames[-1]
    per_frame = {}
    for f in range(first, last + 1):
        data = make_data(f) if f in frames else bpy.data.meshes.new("%s %04d" % (name, f))
        per_frame[f] = bpy.data.objects.new("%s %04d" % (name, f), data)
        frames_collection.objects.link(per_frame[f])
    for layer in bpy.context.view_layer.layer_collection.children:
        for child in [layer] + list(layer.children):
            if child.collection == frames_collection:
                child.exclude = True
    obj = bpy.data.objects.new(name, bpy.data.meshes.new(name))
    obj.parent = parent
    obj.modifiers.new("frame", "NODES").node_group = frame_sequence_group(name, frames_collection, first, material)
    collection.objects.link(obj)
    return obj, per_frame


def _principled(mat):
    mat.use_nodes = True
    return mat.node_tree.nodes.get("Principled BSDF")


def water_material():
    """Clear water: glass-like Principled BSDF (IOR 1.33), a faint blue-green absorption inside the
    closed surface, and shadows that let light through (Cycles cannot sample a sun's caustics through
    glass in a few samples: without this, everything under the water would lie in black shadow)."""
    mat = bpy.data.materials.get("pbf water")
    if mat is not None:
        return mat
    mat = bpy.data.materials.new("pbf water")
    bsdf = _principled(mat)
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf.inputs["Base Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.02
    bsdf.inputs["IOR"].default_value = 1.333
    bsdf.inputs["Transmission"].default_value = 1.0
    output = nodes.get("Material Output")
    shadow = nodes.new("ShaderNodeBsdfTransparent")
    shadow.inputs["Color"].default_value = (0.82, 0.93, 0.92, 1.0)
    path = nodes.new("ShaderNodeLightPath")
    mix = nodes.new("ShaderNodeMixShader")
    links.new(path.outputs["Is Shadow Ray"], mix.inputs["Fac"])
    links.new(bsdf.outputs["BSDF"], mix.inputs[1])
    links.new(shadow.outputs["BSDF"], mix.inputs[2])
    links.new(mix.outputs["Shader"], output.inputs["Surface"])
    absorb = nodes.new("ShaderNodeVolumeAbsorption")
    absorb.inputs["Color"].default_value = (0.45, 0.85, 0.8, 1.0)
    absorb.inputs["Density"].default_value = 2.5  # per metre
    links.new(absorb.outputs["Volume"], output.inputs["Volume"])
    mat.diffuse_color = (0.3, 0.55, 0.9, 1.0)  # viewport
    return mat


def particle_material(max_speed):
    """Principled BSDF coloured by the `speed` attribute, blue (0 m/s) to white (max_speed)."""
    mat = bpy.data.materials.get("pbf particles") or bpy.data.materials.new("pbf particles")
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf = nodes.get("Principled BSDF")
    attribute = nodes.new("ShaderNodeAttribute")
    attribute.attribute_name = "speed"
    scale = nodes.new("ShaderNodeMath")
    scale.operation = "DIVIDE"
    scale.inputs[1].default_value = max(max_speed, 1e-6)
    ramp = nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.elements[0].color = (0.02, 0.15, 0.6, 1.0)
    ramp.color_ramp.elements[1].color = (0.9, 0.95, 1.0, 1.0)
    links.new(attribute.outputs["Fac"], scale.inputs[0])
    links.new(scale.outputs[0], ramp.inputs["Fac"])
    links.new(ramp.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def whitewater_material():
    """White points, weighted by the `type` attribute: spray (0) and foam (1) opaque and faintly
    glowing white, bubbles (2) mostly see-through (WHITEWATER_WEIGHTS)."""
    mat = bpy.data.materials.get("pbf whitewater")
    if mat is not None:
        return mat
    mat = bpy.data.materials.new("pbf whitewater")
    bsdf = _principled(mat)
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf.inputs["Base Color"].default_value = (0.95, 0.97, 1.0, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.5
    bsdf.inputs["Emission"].default_value = (1.0, 1.0, 1.0, 1.0)
    attribute = nodes.new("ShaderNodeAttribute")
    attribute.attribute_name = "type"
    # weight = spray's, foam's or bubble's by type: two steps at 0.5 and 1.5
    is_foam = nodes.new("ShaderNodeMath")
    is_foam.operation = "GREATER_THAN"
    is_foam.inputs[1].default_value = 0.5
    is_bubble = nodes.new("ShaderNodeMath")
    is_bubble.operation = "GREATER_THAN"
    is_bubble.inputs[1].default_value = 1.5
    spray, foam, bubble = WHITEWATER_WEIGHTS
    step1 = nodes.new("ShaderNodeMath")
    step1.operation = "MULTIPLY_ADD"  # is_foam * (foam - spray) + spray
    step1.inputs[1].default_value = foam - spray
    step1.inputs[2].default_value = spray
    weight = nodes.new("ShaderNodeMath")
    weight.operation = "MULTIPLY_ADD"  # is_bubble * (bubble - foam) + step1
    weight.inputs[1].default_value = bubble - foam
    glow = nodes.new("ShaderNodeMath")
    glow.operation = "MULTIPLY"
    glow.inputs[1].default_value = 0.25
    links.new(attribute.outputs["Fac"], is_foam.inputs[0])
    links.new(attribute.outputs["Fac"], is_bubble.inputs[0])
    links.new(is_foam.outputs[0], step1.inputs[0])
    links.new(is_bubble.outputs[0], weight.inputs[0])
    links.new(step1.outputs[0], weight.inputs[2])
    links.new(weight.outputs[0], glow.inputs[0])
    links.new(glow.outputs[0], bsdf.inputs["Emission Strength"])
    clear = nodes.new("ShaderNodeBsdfTransparent")
    mix = nodes.new("ShaderNodeMixShader")
    links.new(weight.outputs[0], mix.inputs["Fac"])
    links.new(clear.outputs["BSDF"], mix.inputs[1])
    links.new(bsdf.outputs["BSDF"], mix.inputs[2])
    links.new(mix.outputs["Shader"], nodes.get("Material Output").inputs["Surface"])
    mat.diffuse_color = (1.0, 1.0, 1.0, 1.0)
    return mat


WHITEWATER_WEIGHTS = (0.9, 1.0, 0.3)  # opacity (and glow) of spray, foam, bubbles


def volume_voxel_size(output):
    surface = output.get("surface") or {}
    return float(surface.get("voxel_size", 0.0))


def box_object(name, lo, hi, parent, collection):
    lo, hi = Vector(lo), Vector(hi)
    mesh = bpy.data.meshes.new(name)
    corners = [(x, y, z) for x in (lo.x, hi.x) for y in (lo.y, hi.y) for z in (lo.z, hi.z)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    mesh.from_pydata(corners, [], faces)
    obj = bpy.data.objects.new(name, mesh)
    obj.parent = parent
    collection.objects.link(obj)
    return obj


def sphere_object(name, center, radius, parent, collection):
    import bmesh
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=32, v_segments=16, radius=radius)
    bm.to_mesh(mesh)
    bm.free()
    for poly in mesh.polygons:
        poly.use_smooth = True
    obj = bpy.data.objects.new(name, mesh)
    obj.location = center
    obj.parent = parent
    collection.objects.link(obj)
    return obj


def read_collider_motion(folder):
    """colliders.csv -> {collider: {frame: ((x, y, z), (rx, ry, rz) degrees)}}; empty when nothing moves."""
    path = os.path.join(folder, "colliders.csv")
    motion = {}
    if os.path.isfile(path):
        with open(path, encoding="utf-8") as f:
            next(f)
            for line in f:
                v = line.strip().split(",")
                motion.setdefault(int(v[2]), {})[int(v[0])] = (tuple(map(float, v[3:6])), tuple(map(float, v[6:9])))
    return motion


def collider_object(name, c, collection):
    """A collider's object, positioned relative to its pivot; returns (object, pivot)."""
    if "box" in c:
        lo, hi = Vector(c["box"]["min"]), Vector(c["box"]["max"])
        pivot = (lo + hi) / 2
        obj = box_object(name, lo - pivot, hi - pivot, None, collection)
        return obj, pivot
    if "sphere" in c:
        obj = sphere_object(name, (0, 0, 0), c["sphere"]["radius"], None, collection)
        return obj, Vector(c["sphere"]["center"])
    shape = c.get("mesh") or c.get("vdb")
    path = shape["file"]
    if "mesh" in c:
        ext = os.path.splitext(path)[1].lower()
        if ext == ".obj":  # pbf's axes as they are: no Y-up conversion (the root object does it)
            bpy.ops.wm.obj_import(filepath=path, forward_axis="Y", up_axis="Z")
        elif ext == ".ply":
            bpy.ops.import_mesh.ply(filepath=path)
        else:
            bpy.ops.import_mesh.stl(filepath=path, axis_forward="Y", axis_up="Z")
        obj = bpy.context.selected_objects[0]
        for other in obj.users_collection:
            other.objects.unlink(obj)
        collection.objects.link(obj)
        obj.name = name
    else:  # a level set: its bounding box (Blender reads the VDB itself where wanted)
        obj = box_object(name, (0, 0, 0), (1, 1, 1), None, collection)
        obj.display_type = "BOUNDS"
    obj.rotation_mode = "XYZ"
    obj.scale = shape["scale"]
    obj.rotation_euler = [math.radians(d) for d in shape["rotate"]]
    obj.location = shape["translate"]
    bpy.context.view_layer.update()
    # pbf's pivot: the centre of the placed vertices' bounds
    placed = [obj.matrix_world @ v.co for v in obj.data.vertices] or [obj.matrix_world @ Vector(v) for v in obj.bound_box]
    pivot = (Vector([min(p[a] for p in placed) for a in range(3)]) + Vector([max(p[a] for p in placed) for a in range(3)])) / 2
    obj.location = Vector(shape["translate"]) - pivot
    return obj, pivot


def new_collection(name, parent):
    collection = bpy.data.collections.new(name)
    parent.children.link(collection)
    return collection


# ------------------------------------------------------------------------------ the look

def nice_length(x):
    """x rounded down to 1, 2 or 5 times a power of ten (tile sizes: 0.1 m, 0.05 m, ...)."""
    power = 10 ** math.floor(math.log10(x))
    return max(m for m in (1, 2, 5, 10) if m * power <= x * (1 + 1e-9)) * power


def tile_material(name, color, grout, tile):
    """Square tiles of side `tile` (m) on the mesh's UVs (which are in metres), with grout lines."""
    mat = bpy.data.materials.new(name)  # the tile size is this import's
    bsdf = _principled(mat)
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    uv = nodes.new("ShaderNodeTexCoord")
    brick = nodes.new("ShaderNodeTexBrick")
    brick.offset = 0.0
    brick.squash = 1.0
    brick.inputs["Scale"].default_value = 1.0
    brick.inputs["Brick Width"].default_value = tile
    brick.inputs["Row Height"].default_value = tile
    brick.inputs["Mortar Size"].default_value = tile * 0.04
    brick.inputs["Mortar Smooth"].default_value = 0.3
    brick.inputs["Bias"].default_value = 0.0
    brick.inputs["Color1"].default_value = color
    brick.inputs["Color2"].default_value = color
    brick.inputs["Mortar"].default_value = grout
    links.new(uv.outputs["UV"], brick.inputs["Vector"])
    links.new(brick.outputs["Color"], bsdf.inputs["Base Color"])
    bsdf.inputs["Roughness"].default_value = 0.35
    bsdf.inputs["Specular"].default_value = 0.3
    mat.diffuse_color = color
    return mat


def matte_material(name, color, roughness=0.8):
    mat = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    bsdf = _principled(mat)
    bsdf.inputs["Base Color"].default_value = color
    bsdf.inputs["Roughness"].default_value = roughness
    bsdf.inputs["Specular"].default_value = 0.2
    mat.diffuse_color = color
    return mat


def slab_object(name, lo, hi, material, collection):
    """A box lo..hi (world axes) whose faces carry UVs in metres: each face's two in-plane axes."""
    lo, hi = Vector(lo), Vector(hi)
    mesh = bpy.data.meshes.new(name)
    corners = [(x, y, z) for x in (lo.x, hi.x) for y in (lo.y, hi.y) for z in (lo.z, hi.z)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    mesh.from_pydata(corners, [], faces)
    uvs = mesh.uv_layers.new(name="UVMap")
    for poly in mesh.polygons:
        normal = max(range(3), key=lambda a: abs(poly.normal[a]))
        a, b = [axis for axis in range(3) if axis != normal]
        for loop in poly.loop_indices:
            co = mesh.vertices[mesh.loops[loop].vertex_index].co
            uvs.data[loop].uv = (co[a], co[b])
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    return obj


def frame_camera(camera, target_points, direction, aspect, margin=0.9):
    """Places the camera along direction (from the target towards the camera) at the distance where
    every target point lies inside the frame, scaled by margin."""
    centre = sum(target_points, Vector()) / len(target_points)
    direction = Vector(direction).normalized()
    rotation = (-direction).to_track_quat("-Z", "Y")
    camera.rotation_euler = rotation.to_euler()
    lens, sensor = camera.data.lens, camera.data.sensor_width
    half_w = sensor / 2 / lens if aspect >= 1 else sensor / 2 / lens * aspect
    half_h = half_w / aspect
    to_camera = rotation.to_matrix().inverted()
    near, far = 0.0, 1e3 * max((p - centre).length for p in target_points) + 1.0

    def fits(distance):
        eye = centre + direction * distance
        for p in target_points:
            q = to_camera @ (p - eye)
            depth = -q.z
            if depth <= 0 or abs(q.x) > margin * half_w * depth or abs(q.y) > margin * half_h * depth:
                return False
        return True
    for _ in range(60):
        mid = (near + far) / 2
        near, far = (near, mid) if fits(mid) else (mid, far)
    camera.location = centre + direction * far
    camera.data.clip_end = max(camera.data.clip_end, 50 * far)


def build_stage(scene, root, domain, parent):
    """The default look (see the header): "pbf stage" with the tank, the ground, the sun and the
    camera; the sky world; Cycles and colour management settings."""
    stage = new_collection("pbf stage", parent)
    corners = [root.matrix_world @ Vector((x, y, z))
               for x in (domain["min"][0], domain["max"][0]) for y in (domain["min"][1], domain["max"][1])
               for z in (domain["min"][2], domain["max"][2])]
    lo = Vector([min(c[a] for c in corners) for a in range(3)])
    hi = Vector([max(c[a] for c in corners) for a in range(3)])
    size = hi - lo
    extent = max(size.length, 1e-3)
    tile = nice_length(max(size.x, size.y) / 16)
    wall = tile / 2  # thickness

    # The tank: the domain's floor, back (+y, away from the camera) and side walls, their inner
    # faces on the domain's faces (what the simulation's walls are). The surface pbf meshes may poke
    # half a spacing into them: hidden inside.
    tiles = tile_material("pbf tiles", (0.82, 0.84, 0.84, 1.0), (0.25, 0.28, 0.3, 1.0), tile)
    tank = [
        slab_object("pbf tank floor", (lo.x - wall, lo.y, lo.z - wall), (hi.x + wall, hi.y + wall, lo.z), tiles, stage),
        slab_object("pbf tank back", (lo.x - wall, hi.y, lo.z), (hi.x + wall, hi.y + wall, hi.z), tiles, stage),
        slab_object("pbf tank left", (lo.x - wall, lo.y, lo.z), (lo.x, hi.y, hi.z), tiles, stage),
        slab_object("pbf tank right", (hi.x, lo.y, lo.z), (hi.x + wall, hi.y, hi.z), tiles, stage),
    ]
    for side in tank[2:]:
        side.visible_shadow = False  # a sun from the side would darken the water along the wall
    ground_size = 40 * extent
    centre = (lo + hi) / 2
    ground = slab_object("pbf ground", (centre.x - ground_size, centre.y - ground_size, lo.z - wall - 0.01 * tile),
                         (centre.x + ground_size, centre.y + ground_size, lo.z - wall),
                         matte_material("pbf ground", (0.07, 0.068, 0.065, 1.0)), stage)

    # Sun and sky, the sun high over the camera's right shoulder.
    sun_elevation, sun_azimuth = math.radians(60), math.radians(10)  # azimuth from -y (the camera side)
    to_sun = Vector((math.sin(sun_azimuth) * math.cos(sun_elevation), -math.cos(sun_azimuth) * math.cos(sun_elevation),
                     math.sin(sun_elevation)))
    sun = bpy.data.objects.new("pbf sun", bpy.data.lights.new("pbf sun", "SUN"))
    sun.rotation_euler = (-to_sun).to_track_quat("-Z", "Y").to_euler()
    sun.data.energy = 2.5
    sun.data.angle = math.radians(3)
    stage.objects.link(sun)
    world = scene.world or bpy.data.worlds.new("World")
    scene.world = world
    world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    background = nodes.get("Background") or nodes.new("ShaderNodeBackground")
    if not any(l.from_node == background for l in links):
        output = next((n for n in nodes if n.type == "OUTPUT_WORLD"), None) or nodes.new("ShaderNodeOutputWorld")
        links.new(background.outputs["Background"], output.inputs["Surface"])
    sky = nodes.get("pbf sky") or nodes.new("ShaderNodeTexSky")
    sky.name = "pbf sky"
    sky.sky_type = "NISHITA"
    sky.sun_disc = False  # the sun lamp is the sun (sampled directly: less noise)
    sky.sun_elevation = sun_elevation
    sky.sun_rotation = math.atan2(-to_sun.x, to_sun.y)  # Nishita: rotation 0 puts the sun towards +y
    sky.altitude = 0.0
    sky.air_density, sky.dust_density, sky.ozone_density = 1.0, 1.5, 1.0
    links.new(sky.outputs["Color"], background.inputs["Color"])
    background.inputs["Strength"].default_value = 0.3
    world.color = (0.55, 0.6, 0.65)  # viewport

    camera = bpy.data.objects.new("pbf camera", bpy.data.cameras.new("pbf camera"))
    camera.data.lens = 40
    aspect = scene.render.resolution_x / max(scene.render.resolution_y, 1)
    frame_camera(camera, [Vector(c) for t in tank for c in t.bound_box], (0.3, -1.6, 0.85), aspect, margin=0.88)
    stage.objects.link(camera)
    scene.camera = camera

    scene.render.engine = "CYCLES"
    cycles = scene.cycles
    cycles.device = "CPU"
    cycles.use_denoising = False  # Debian's Blender is built without OpenImageDenoise
    cycles.max_bounces = 16
    cycles.transmission_bounces = 16  # water: a ray crosses many surfaces in the splash
    cycles.transparent_max_bounces = 16
    cycles.glossy_bounces = 4
    cycles.diffuse_bounces = 2
    cycles.volume_bounces = 0
    cycles.caustics_reflective = False
    cycles.caustics_refractive = False
    cycles.blur_glossy = 1.0
    cycles.sample_clamp_indirect = 4.0
    scene.view_settings.view_transform = "Filmic"
    scene.view_settings.look = "Medium High Contrast"
    scene.view_settings.exposure = 0.0
    return {"camera": camera, "sun": sun, "stage": stage, "tank": tank, "ground": ground}


# ------------------------------------------------------------------------------ the import

def import_folder(folder, context=None):
    """Builds the scene from a pbf output folder. Returns a dict of what was made."""
    context = context or bpy.context
    folder = os.path.abspath(folder)
    resolved = read_scene(folder)
    name = resolved.get("name", "scene")
    output, solver, domain = resolved["output"], resolved.get("solver", {}), resolved["domain"]
    fps = float(output.get("fps", 30))
    last_frame = int(output.get("frames", 90))
    spacing = float(solver.get("particle_spacing", 0.02))
    gravity = solver.get("gravity", [0, -9.81, 0])

    scene = context.scene
    scene.frame_start, scene.frame_end = 0, last_frame
    scene.frame_set(0)
    scene.render.fps = max(1, round(fps))
    scene.render.fps_base = scene.render.fps / fps
    scene.unit_settings.system = "METRIC"

    top = new_collection("pbf " + name, scene.collection)
    root = bpy.data.objects.new("pbf", None)
    root.matrix_world = up_rotation(gravity)
    top.objects.link(root)
    made = {"root": root, "collection": top, "name": name, "fps": fps, "frames": last_frame}

    # The VDB sequence and its surface.
    vdbs = frames_in(os.path.join(folder, "surface"), name, "vdb")
    meshes = frames_in(os.path.join(folder, "mesh"), name, "ply")
    if vdbs:
        first = min(vdbs)
        volume = bpy.data.volumes.new("pbf volume")
        volume.filepath = vdbs[first]
        volume.is_sequence = True
        volume.frame_start = first               # Blender frame f shows file f:
        volume.frame_offset = first - 1          # file = f - frame_start + 1 + frame_offset
        volume.frame_duration = max(vdbs) - first + 1
        volume.sequence_mode = "CLIP"
        volume.grids.load()
        # The velocity grid is named only when the file has one (output.surface.velocity_grid):
        # Blender prints "Error: Could not find grid with name ..." for a name the file lacks,
        # the empty name included. A new volume names none, which is right for a file without.
        grid_names = [g.name for g in volume.grids]
        velocity = next((g for g in ("vel", "velocity") if g in grid_names), None)
        if velocity:
            volume.velocity_grid = velocity
        volume.velocity_unit = "SECOND"          # pbf writes m/s; Blender's default is per frame
        volume_object = bpy.data.objects.new("pbf volume", volume)
        volume_object.parent = root
        volume_object.hide_render = True         # its density would render as haze
        volume_object.display_type = "BOUNDS"
        top.objects.link(volume_object)
        made["volume"] = volume_object
        if not meshes:
            surface = bpy.data.objects.new("pbf surface", bpy.data.meshes.new("pbf surface"))
            surface.parent = root
            to_mesh = surface.modifiers.new("surface", "VOLUME_TO_MESH")
            to_mesh.object = volume_object
            to_mesh.grid_name = "surface"
            to_mesh.threshold = 0.0
            to_mesh.resolution_mode = "GRID"
            to_mesh.use_smooth_shade = True
            # Blender's Volume to Mesh puts the mesh half a voxel off along +x, +y, +z (OpenVDB's
            # own volumeToMesh does not): moved back, it lies where the level set's zero is. (The
            # modifier places its mesh by the volume object, so the object's location cannot do it.)
            voxel = abs(volume.grids[0].matrix_object[0][0]) if len(volume.grids) else volume_voxel_size(output)
            surface.modifiers.new("half voxel", "NODES").node_group = translate_group(
                "pbf half voxel", (-voxel / 2, -voxel / 2, -voxel / 2))
            made["surface_kind"] = "Volume to Mesh of `surface` at 0"
            surface.data.materials.append(water_material())
            top.objects.link(surface)
            made["surface"] = surface
    if meshes:
        def import_mesh(f):
            bpy.ops.import_mesh.ply(filepath=meshes[f])
            obj = context.selected_objects[0]
            data = obj.data
            bpy.data.objects.remove(obj)
            data.name = "pbf mesh %04d" % f
            return data
        surface, _ = sequence_object("pbf mesh", sorted(meshes), import_mesh, root, top, material=water_material())
        made["surface"] = surface
        made["surface_kind"] = "pbf's meshes"

    # The particles: a point cloud per frame, shown by one object.
    plys = frames_in(os.path.join(folder, "particles"), name, "ply")
    if plys:
        loaded = {f: read_particles_ply(path) for f, path in plys.items()}
        max_speed = max((float(np.linalg.norm(v, axis=1).max()) if len(v) else 0.0) for _, v, _, _ in loaded.values())

        def particle_mesh(f):
            p, v, density, ids = loaded[f]
            mesh = bpy.data.meshes.new("pbf particles %04d" % f)
            mesh.vertices.add(len(p))
            mesh.vertices.foreach_set("co", p.ravel())
            for attr, kind, values in (("velocity", "FLOAT_VECTOR", v.ravel()),
                                       ("speed", "FLOAT", np.linalg.norm(v, axis=1).astype(np.float32)),
                                       ("density", "FLOAT", density), ("particle_id", "INT", ids.astype(np.int32))):
                a = mesh.attributes.new(attr, kind, "POINT")
                a.data.foreach_set("vector" if kind == "FLOAT_VECTOR" else "value", values)
            mesh.update()
            return mesh

        particles, per_frame = sequence_object("pbf particles", sorted(plys), particle_mesh, root, top)
        particles.modifiers.new("points", "NODES").node_group = points_group(spacing / 2, particle_material(max_speed))
        particles.hide_render = True  # the water surface renders; the camera icon turns them on
        made["particles"] = particles
        made["particle_frames"] = per_frame

    elif frames_in(os.path.join(folder, "particles"), name, "vtu"):
        made["note"] = ("particles: only VTU frames here, which Blender cannot read; add ply to "
                        "output.particles.format (e.g. format: [vtu, ply]) and run again")

    # Whitewater (spray, foam, bubbles), where pbf wrote it: small white points, rendered.
    whitewater_dir = os.path.join(folder, "whitewater")
    spray_plys = frames_in(whitewater_dir, name, "ply")
    if spray_plys:
        loaded_ww = {f: read_whitewater_ply(path) for f, path in spray_plys.items()}

        def whitewater_mesh(f):
            p, v, kind, age, ids = loaded_ww[f]
            mesh = bpy.data.meshes.new("pbf whitewater %04d" % f)
            mesh.vertices.add(len(p))
            mesh.vertices.foreach_set("co", p.ravel())
            # `type` (0 spray, 1 foam, 2 bubble; Cycles' Attribute node reads it too), velocity (m/s),
            # age (s) and the whitewater particle's id (Blender reserves the name `id`).
            for attr, kind_name, values in (("type", "INT", kind.astype(np.int32)),
                                            ("velocity", "FLOAT_VECTOR", v.ravel()), ("age", "FLOAT", age),
                                            ("particle_id", "INT", ids.astype(np.int32))):
                a = mesh.attributes.new(attr, kind_name, "POINT")
                a.data.foreach_set("vector" if kind_name == "FLOAT_VECTOR" else "value", values)
            mesh.update()
            return mesh

        whitewater, ww_frames = sequence_object("pbf whitewater", sorted(spray_plys), whitewater_mesh, root, top)
        whitewater.modifiers.new("points", "NODES").node_group = points_group(
            spacing / 8, whitewater_material(), "pbf whitewater points")
        made["whitewater"] = whitewater
        made["whitewater_frames"] = ww_frames
    elif frames_in(whitewater_dir, name, "vtu"):
        made.setdefault("note", "whitewater: only VTU frames here, which Blender cannot read; "
                                "pbf writes whitewater PLY beside them when output.particles.format has ply")

    # Colliders and the domain box. Each collider turns about its centre at rest (its pivot): a
    # mesh object whose vertices sit relative to the pivot (or, for mesh files, the file placed
    # by the scene's scale, rotate and translate), under an empty at the pivot that the motion
    # pbf wrote (colliders.csv) moves and turns frame by frame.
    solids = new_collection("pbf colliders", top)
    motion = read_collider_motion(folder)
    made["colliders"] = []
    for i, c in enumerate(resolved.get("colliders") or []):
        obj, pivot = collider_object("pbf collider %d" % i, c, solids)
        if obj.type == "MESH" and not obj.data.materials:
            obj.data.materials.append(matte_material("pbf collider", (0.3, 0.32, 0.36, 1.0), 0.5))
        holder = bpy.data.objects.new("pbf collider %d motion" % i, None)
        holder.parent = root
        holder.location = pivot
        holder.rotation_mode = "XYZ"
        solids.objects.link(holder)
        obj.parent = holder
        for f, (origin, degrees) in sorted(motion.get(i, {}).items()):
            holder.location = origin
            holder.rotation_euler = [math.radians(d) for d in degrees]
            holder.keyframe_insert("location", frame=f)
            holder.keyframe_insert("rotation_euler", frame=f)
        made["colliders"].append(obj)
    box = box_object("pbf domain", domain["min"], domain["max"], root, top)
    box.display_type = "WIRE"
    box.hide_render = True
    made["domain"] = box

    # The look of a first render: the domain drawn as a tiled tank (floor, back and side walls; the
    # front is open to the camera) on a ground plane, under a sky, lit by a sun; a camera that frames
    # the tank; Cycles with Filmic. All of it lives in "pbf stage": delete or hide it to light the
    # scene yourself.
    made.update(build_stage(scene, root, domain, top))
    context.view_layer.update()  # world matrices of the parented objects
    return made


# ------------------------------------------------------------------------------ add-on

class PBF_OT_import_folder(bpy.types.Operator):
    """Load a pbf output folder (scene.yaml, surface/, particles/)"""
    bl_idname = "import_scene.pbf_folder"
    bl_label = "Import pbf output folder"
    bl_options = {"REGISTER", "UNDO"}
    directory: bpy.props.StringProperty(subtype="DIR_PATH")

    def execute(self, context):
        try:
            made = import_folder(self.directory, context)
        except (RuntimeError, OSError, KeyError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        if "note" in made:
            self.report({"WARNING"}, made["note"])
        return {"FINISHED"}

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}


def _menu(self, context):
    self.layout.operator(PBF_OT_import_folder.bl_idname, text="pbf output folder")


def register():
    bpy.utils.register_class(PBF_OT_import_folder)
    bpy.types.TOPBAR_MT_file_import.append(_menu)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(_menu)
    bpy.utils.unregister_class(PBF_OT_import_folder)


# ------------------------------------------------------------------------------ command line

def _main(argv):
    import argparse
    parser = argparse.ArgumentParser(prog="blender [-b] --python pbf_import.py --",
                                     description="Load a pbf output folder into Blender.")
    parser.add_argument("folder", help="output folder of `pbf run` (holds scene.yaml)")
    parser.add_argument("--save", help="save the .blend here (default in the background: FOLDER/<name>.blend)")
    parser.add_argument("--render", nargs=2, metavar=("FRAME", "PNG"), help="render one frame with Cycles")
    parser.add_argument("--size", default="640x360", help="render size WxH (default 640x360)")
    parser.add_argument("--samples", type=int, default=16, help="Cycles samples (default 16)")
    args = parser.parse_args(argv)

    # A fresh scene: drop the startup file's cube, camera and light.
    for obj in list(bpy.context.scene.collection.all_objects):
        bpy.data.objects.remove(obj)
    scene = bpy.context.scene
    if args.render:  # before the import: the camera frames the tank for this aspect
        width, height = (int(x) for x in args.size.lower().split("x"))
        scene.render.resolution_x, scene.render.resolution_y = width, height
        scene.render.resolution_percentage = 100
    made = import_folder(args.folder)
    print("pbf: loaded %s: frames 0..%d at %g fps; %d particle frames; %d whitewater frames; surface: %s; "
          "%d colliders" % (made["name"], made["frames"], made["fps"], len(made.get("particle_frames", {})),
                            len(made.get("whitewater_frames", {})), made.get("surface_kind", "none"),
                            len(made["colliders"])))
    if "note" in made:
        print("pbf: note: " + made["note"])
    if args.render:
        scene.cycles.samples = args.samples
        scene.frame_set(int(args.render[0]))
        scene.render.filepath = os.path.abspath(args.render[1])
        bpy.ops.render.render(write_still=True)
        print("pbf: rendered frame %s to %s" % (args.render[0], scene.render.filepath))
    save = args.save or (os.path.join(os.path.abspath(args.folder), made["name"] + ".blend") if bpy.app.background else None)
    if save:
        scene.frame_set(0)
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(save), relative_remap=True)
        print("pbf: saved %s; open it with: blender %s" % (save, save))


if __name__ == "__main__":
    if "--" in sys.argv:
        try:
            _main(sys.argv[sys.argv.index("--") + 1:])
        except RuntimeError as e:
            print("pbf_import: " + str(e), file=sys.stderr)
            sys.exit(2)
    else:
        register()
