# Renders a unit sphere in Blender 3.4 Cycles the way `ctfit render` does, to a float EXR.
#
#   blender -b --factory-startup --python-exit-code 1 --python render_export.py -- \
#       --out OUT.exr [--size 128 | --width W --height H] [--circle CX,CY,R] [--light X,Y,Z]
#       (--material-script EXPORT.py | --diffuse R,G,B | --principled [--base-color R,G,B
#        --metallic M --specular S --specular-tint T --roughness R --ior I])
#   ... -- --batch JOBS.json   (a JSON list of such argument lists: one Blender start-up for all)
#
# Scene (ctfit's, docs/conventions.md): camera frame x right, y up, z toward the camera is
# Blender's world frame, the camera an orthographic one at +z looking down -z; so n, l and v
# are given in the same numbers as ctfit's. One point of radius 1 (Cycles renders point cloud
# points as exact spheres), a sun of strength 1 (Cycles: irradiance 1 W/m^2 at normal
# incidence) and angle 0 (a delta light), a black world, direct light only.
import argparse
import math
import sys

import bpy
from mathutils import Vector


def parse_args(argv):
    p = argparse.ArgumentParser(prog="render_export.py")
    p.add_argument("--out", required=True)
    p.add_argument("--size", type=int, default=128)
    p.add_argument("--width", type=int)
    p.add_argument("--height", type=int)
    p.add_argument("--circle", help="cx,cy,r in pixels (default: centred, r = 0.4 min(W,H))")
    p.add_argument("--light", default="0,0,1", help="direction toward the light, camera frame")
    p.add_argument("--samples", type=int, default=64, help="AA samples per pixel")
    p.add_argument("--filter-width", type=float, default=1.0, help="Box filter width, pixels")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    mode = p.add_mutually_exclusive_group(required=True)
    mode.add_argument("--material-script", help="a `ctfit export --to blender` script")
    mode.add_argument("--diffuse", help="Diffuse BSDF colour R,G,B (linear)")
    mode.add_argument("--principled", action="store_true", help="Principled BSDF from the inputs below")
    p.add_argument("--base-color", default="0.8,0.8,0.8")
    p.add_argument("--metallic", type=float, default=0.0)
    p.add_argument("--specular", type=float, default=0.5)
    p.add_argument("--specular-tint", type=float, default=0.0)
    p.add_argument("--roughness", type=float, default=0.5)
    p.add_argument("--ior", type=float, default=1.45)
    p.add_argument("--distribution", default="GGX", help="GGX (single scatter) or MULTI_GGX")
    a = p.parse_args(argv)
    a.width = a.width or a.size
    a.height = a.height or a.size
    return a


def floats(text, n):
    v = [float(x) for x in text.split(",")]
    if len(v) != n:
        raise SystemExit(f"render_export.py: expected {n} numbers, got {text!r}")
    return v


def material_from_args(a):
    """The material to render, and a dict of what its BSDF inputs read back as."""
    if a.material_script:
        code = open(a.material_script).read()
        exec(compile(code, a.material_script, "exec"), {"__name__": "__ctfit_export__"})
        mat = bpy.data.materials["ctfit_material"]
    else:
        mat = bpy.data.materials.new("harness_material")
        mat.use_nodes = True
        nodes = mat.node_tree.nodes
        bsdf = nodes.get("Principled BSDF")
        if a.diffuse:
            out = nodes.get("Material Output")
            nodes.remove(bsdf)
            bsdf = nodes.new("ShaderNodeBsdfDiffuse")
            bsdf.inputs["Color"].default_value = (*floats(a.diffuse, 3), 1.0)
            bsdf.inputs["Roughness"].default_value = 0.0  # Lambert (Oren-Nayar off)
            mat.node_tree.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
        else:
            bsdf.distribution = a.distribution
            bsdf.inputs["Base Color"].default_value = (*floats(a.base_color, 3), 1.0)
            for name, value in (("Metallic", a.metallic), ("Specular", a.specular),
                                ("Specular Tint", a.specular_tint), ("Roughness", a.roughness),
                                ("IOR", a.ior)):
                bsdf.inputs[name].default_value = value
    return mat


def report_inputs(mat, out):
    """Prints the BSDF's inputs as Blender holds them (the socket ranges may clamp values)."""
    for node in mat.node_tree.nodes:
        if node.type in ("BSDF_PRINCIPLED", "BSDF_DIFFUSE"):
            vals = {}
            for s in node.inputs:
                if hasattr(s, "default_value") and s.name in (
                        "Base Color", "Color", "Metallic", "Specular", "Specular Tint", "Roughness", "IOR"):
                    v = s.default_value
                    vals[s.name] = [round(x, 6) for x in v][:3] if hasattr(v, "__len__") else round(v, 6)
            extra = f" distribution={node.distribution}" if node.type == "BSDF_PRINCIPLED" else ""
            print(f"render_export: {out}: {node.type}{extra} {vals}")


def sphere_object(mat):
    """One point of radius 1 at the origin via geometry nodes (Mesh to Points)."""
    mesh = bpy.data.meshes.new("point")
    mesh.from_pydata([(0.0, 0.0, 0.0)], [], [])
    obj = bpy.data.objects.new("sphere", mesh)
    bpy.context.scene.collection.objects.link(obj)
    ng = bpy.data.node_groups.new("to_sphere", "GeometryNodeTree")
    ng.inputs.new("NodeSocketGeometry", "Geometry")
    ng.outputs.new("NodeSocketGeometry", "Geometry")
    gin, gout = ng.nodes.new("NodeGroupInput"), ng.nodes.new("NodeGroupOutput")
    pts = ng.nodes.new("GeometryNodeMeshToPoints")
    pts.inputs["Radius"].default_value = 1.0
    setm = ng.nodes.new("GeometryNodeSetMaterial")
    setm.inputs["Material"].default_value = mat
    ng.links.new(gin.outputs["Geometry"], pts.inputs["Mesh"])
    ng.links.new(pts.outputs["Points"], setm.inputs["Geometry"])
    ng.links.new(setm.outputs["Geometry"], gout.inputs["Geometry"])
    mod = obj.modifiers.new("to_sphere", "NODES")
    mod.node_group = ng
    return obj


def camera_and_light(a):
    scene = bpy.context.scene
    w, h = a.width, a.height
    cx, cy, r = floats(a.circle, 3) if a.circle else (w / 2, h / 2, 0.4 * min(w, h))
    cam_data = bpy.data.cameras.new("camera")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = max(w, h) / r  # world units across the larger side; sphere radius 1
    cam_data.clip_start, cam_data.clip_end = 0.01, 100.0
    cam = bpy.data.objects.new("camera", cam_data)
    # Rotation 0 looks down -z with +y up. The image centre sits at the camera; the sphere's
    # centre must land at pixel (cx, cy), image y down.
    cam.location = ((w / 2 - cx) / r, (cy - h / 2) / r, 10.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    sun_data = bpy.data.lights.new("sun", "SUN")
    sun_data.energy = 1.0
    sun_data.angle = 0.0
    sun = bpy.data.objects.new("sun", sun_data)
    l = Vector(floats(a.light, 3)).normalized()
    # A sun shines along its local -z: its +z must point toward the light.
    sun.rotation_euler = l.to_track_quat("Z", "Y").to_euler()
    scene.collection.objects.link(sun)


def render_settings(a):
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = a.samples
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.seed = a.seed
    c.max_bounces = 0  # direct light only: a convex sphere under a black world
    c.diffuse_bounces = c.glossy_bounces = c.transmission_bounces = 0
    c.light_sampling_threshold = 0.0  # no probabilistic light termination
    c.sample_clamp_direct = c.sample_clamp_indirect = 0.0
    c.blur_glossy = 0.0  # no filter glossy (it widens the GGX lobe)
    c.pixel_filter_type = "BOX"
    c.filter_width = a.filter_width
    c.film_exposure = 1.0
    scene.render.threads_mode = "FIXED"
    scene.render.threads = a.threads
    scene.render.resolution_x, scene.render.resolution_y = a.width, a.height
    scene.render.resolution_percentage = 100
    scene.render.dither_intensity = 0.0
    vs = scene.view_settings
    vs.view_transform, vs.look, vs.exposure, vs.gamma = "Standard", "None", 0.0, 1.0
    scene.display_settings.display_device = "sRGB"
    world = scene.world or bpy.data.worlds.new("world")
    scene.world = world
    world.use_nodes = True
    bg = world.node_tree.nodes.get("Background")
    bg.inputs["Color"].default_value = (0, 0, 0, 1)
    bg.inputs["Strength"].default_value = 0.0
    im = scene.render.image_settings
    im.file_format, im.color_mode, im.color_depth, im.exr_codec = "OPEN_EXR", "RGB", "32", "ZIP"
    scene.render.filepath = a.out
    scene.render.use_file_extension = False


def render(argv):
    a = parse_args(argv)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    mat = material_from_args(a)
    report_inputs(mat, a.out)
    sphere_object(mat)
    camera_and_light(a)
    render_settings(a)
    bpy.ops.render.render(write_still=True)
    print(f"render_export: wrote {a.out} ({a.width}x{a.height}, {a.samples} spp)")


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if argv[:1] == ["--batch"] and len(argv) == 2:
        import json
        for job in json.load(open(argv[1])):
            render(job)
    else:
        render(argv)


main()
