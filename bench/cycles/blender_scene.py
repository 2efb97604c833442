"""Builds the comparison scene in Blender and renders it with Cycles (CPU) into an EXR.

Run headless, by the driver:
    blender -b --factory-startup --python-exit-code 1 --python blender_scene.py -- JOB.json OUT.exr SPP SEED THREADS

JOB.json comes from scene.blender_job(): every number is already in Blender's units, this
script only sets them. Only Blender's bundled Python and bpy/mathutils are used.
"""
import json
import math
import os
import sys

import bpy
from mathutils import Matrix


def read_obj(path):
    verts, faces = [], []
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                verts.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == "f":
                faces.append(tuple(int(x.split("/")[0]) - 1 for x in t[1:]))
    return verts, faces


def mesh_object(name, path, smooth):
    verts, faces = read_obj(path)
    me = bpy.data.meshes.new(name)
    me.from_pydata(verts, [], faces)
    me.validate()
    me.update()
    for p in me.polygons:
        p.use_smooth = smooth
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    return ob


def material(name):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    return mat, nt, out


def main(job_path, out_path, spp, seed, threads):
    job = json.load(open(job_path))
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    cy = scene.cycles
    cy.device = "CPU"
    cy.samples = spp
    cy.seed = seed
    cy.use_animated_seed = False
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    cy.time_limit = 0
    # Bounces: the same cap on every kind, nothing clamped or culled.
    B = job["max_bounces"]
    cy.max_bounces = B
    cy.diffuse_bounces = B
    cy.glossy_bounces = B
    cy.transmission_bounces = B
    cy.transparent_max_bounces = B
    cy.volume_bounces = 0
    cy.min_light_bounces = 0
    cy.min_transparent_bounces = 0
    cy.sample_clamp_direct = 0.0
    cy.sample_clamp_indirect = 0.0
    cy.light_sampling_threshold = 0.0
    cy.blur_glossy = 0.0
    cy.pixel_filter_type = "BOX"
    cy.filter_width = job["filter_width"]
    cy.film_exposure = 1.0
    scene.render.use_persistent_data = False
    scene.render.threads_mode = "FIXED"
    scene.render.threads = threads
    scene.render.resolution_x, scene.render.resolution_y = job["resolution"]
    scene.render.resolution_percentage = 100
    scene.render.pixel_aspect_x = scene.render.pixel_aspect_y = 1.0
    scene.render.film_transparent = False
    scene.render.fps = 24
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_mode = "RGBA"
    scene.render.image_settings.color_depth = "32"
    scene.render.image_settings.exr_codec = "ZIP"
    scene.render.use_stamp_render_time = True
    # Motion blur: a centred shutter of `shutter` frames around the rendered frame 1.
    scene.render.use_motion_blur = job["motion_blur"]
    scene.render.motion_blur_shutter = job["shutter"]
    if hasattr(scene.render, "motion_blur_position"):
        scene.render.motion_blur_position = "CENTER"
    if hasattr(cy, "rolling_shutter_type"):
        cy.rolling_shutter_type = "NONE"

    # World: constant grey radiance.
    world = bpy.data.worlds.new("world")
    scene.world = world
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    g = job["world"]
    bg.inputs["Color"].default_value = (g, g, g, 1.0)
    bg.inputs["Strength"].default_value = 1.0

    # Camera.
    cam_data = bpy.data.cameras.new("camera")
    cam_data.type = "PERSP"
    cam_data.sensor_fit = "VERTICAL"
    cam_data.angle_y = math.radians(job["fov_y"])
    cam_data.clip_start = 0.01
    cam_data.clip_end = 1000.0
    cam_data.dof.use_dof = False
    cam = bpy.data.objects.new("camera", cam_data)
    scene.collection.objects.link(cam)
    cam.matrix_world = Matrix(job["camera_matrix"])
    scene.camera = cam

    # Square area light, emitting along its local -Z.
    light_data = bpy.data.lights.new("key", "AREA")
    light_data.shape = "SQUARE"
    light_data.size = job["light_size"]
    light_data.energy = job["light_power"]
    light_data.color = (1.0, 1.0, 1.0)
    if hasattr(light_data, "spread"):
        light_data.spread = math.pi  # Lambertian emitter
    light_data.cycles.cast_shadow = True
    light_data.cycles.use_multiple_importance_sampling = True
    light = bpy.data.objects.new("key", light_data)
    scene.collection.objects.link(light)
    light.matrix_world = Matrix(job["light_matrix"])

    # Floor: Lambertian.
    floor = mesh_object("floor", job["floor_obj"], smooth=False)
    mat, nt, out = material("floor")
    diff = nt.nodes.new("ShaderNodeBsdfDiffuse")
    a = job["floor_albedo"]
    diff.inputs["Color"].default_value = (a, a, a, 1.0)
    diff.inputs["Roughness"].default_value = 0.0
    nt.links.new(diff.outputs["BSDF"], out.inputs["Surface"])
    floor.data.materials.append(mat)

    # Head: Catmull-Clark at the render level, on the limit surface, smooth shaded.
    head = mesh_object("head", job["head_obj"], smooth=True)
    sub = head.modifiers.new("subdiv", "SUBSURF")
    sub.subdivision_type = "CATMULL_CLARK"
    sub.levels = job["head_level"]
    sub.render_levels = job["head_level"]
    sub.use_limit_surface = True
    sub.quality = 3
    mat, nt, out = material("head")
    sss = nt.nodes.new("ShaderNodeSubsurfaceScattering")
    sss.falloff = "BURLEY"
    c = job["sss_color"]
    sss.inputs["Color"].default_value = (c, c, c, 1.0)
    sss.inputs["Scale"].default_value = job["sss_scale"]
    sss.inputs["Radius"].default_value = tuple(job["sss_radius"])
    nt.links.new(sss.outputs["BSSRDF"], out.inputs["Surface"])
    head.data.materials.append(mat)
    head.rotation_mode = "AXIS_ANGLE"
    axis = job["axis"]
    for frame, t, deg in job["head_keys"]:
        head.location = t
        head.rotation_axis_angle = (math.radians(deg), axis[0], axis[1], axis[2])
        head.keyframe_insert("location", frame=frame)
        head.keyframe_insert("rotation_axis_angle", frame=frame)
    if head.animation_data and head.animation_data.action:
        for fc in head.animation_data.action.fcurves:
            for kp in fc.keyframe_points:
                kp.interpolation = "LINEAR"
    head.cycles.use_motion_blur = job["motion_blur"]
    head.cycles.motion_steps = job["motion_steps"]

    scene.frame_start = scene.frame_end = 1
    scene.frame_set(1)
    scene.render.filepath = out_path
    scene.render.use_file_extension = False
    bpy.ops.render.render(write_still=True)
    if not os.path.exists(out_path):
        raise RuntimeError("Cycles wrote no image to " + out_path)


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 5:
        sys.stderr.write("usage: blender -b --factory-startup --python blender_scene.py -- JOB.json OUT.exr SPP SEED "
                         "THREADS\n")
        sys.exit(2)
    main(argv[0], argv[1], int(argv[2]), int(argv[3]), int(argv[4]))
