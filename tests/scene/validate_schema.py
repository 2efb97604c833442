#!/usr/bin/env python3
"""Validates shot files against docs/shot.schema.json (ctest: scene_schema_validates_shots).

- every examples/*/*.json and every tests/scenes/*.json must be valid (so every JSON file
  in an example directory must be a shot file); duplicate keys count as invalid, as in
  the loader;
- every tests/scenes/bad/*.json must be rejected, except the few whose fault only the
  loader can see (a missing file, a dangling name, a singular matrix):
  those must be accepted, which also proves that the schema is not stricter than the
  format.

Needs Debian's python3-jsonschema (draft 2020-12 support, 4.x).
"""
import argparse
import glob
import json
import os
import sys

# Bad shots that are schema-valid: their error needs the filesystem or cross-references.
LOADER_ONLY = {
    "dangling_material.json",
    "missing_map.json",
    "missing_mesh.json",
    "singular_matrix.json",
    "keys_out_of_order.json",  # ordering between array items
    # other files: missing, a directory, sequence frames, OCIO names
    "mesh_is_directory.json",
    "sequence_missing.json",
    "sequence_shutter_span.json",
    "sequence_motion_aov_span.json",
    "color_config_missing.json",
    "color_display_unknown.json",
    "color_view_unknown.json",
    "color_working_space_unknown.json",
    # relations between values: equal, parallel or ordered pairs, products, uniqueness
    "animation_and_transform.json",
    "camera_eye_is_target.json",
    "camera_up_parallel.json",
    "camera_shutter_reversed.json",
    "camera_matrix_scaled.json",
    "camera_key_matrix_scale.json",
    "frames_reversed.json",
    "key_shear.json",
    "duplicate_light_name.json",
    "duplicate_object_name.json",
    "two_environments.json",
    "light_radiance_overflow.json",
    "quad_parallel_edges.json",
    "quad_tiny_area.json",
    "object_quaternion_zero.json",
    "sss_scale_tiny.json",
    "sss_radius_huge.json",
    "sss_lobe_tiny.json",
    "sss_lobes_weightless.json",
    # found while the frame is built: the mesh's extent, the profile against its positions
    "object_reach.json",
    "sss_probes_too_short.json",
}


def load(path):
    """Parses JSON, rejecting duplicate keys as the loader does."""

    def no_duplicates(pairs):
        keys = [k for k, _ in pairs]
        dup = sorted({k for k in keys if keys.count(k) > 1})
        if dup:
            raise ValueError(f"duplicate key(s) {dup}")
        return dict(pairs)

    def finite(text):
        v = float(text)
        if v in (float("inf"), float("-inf")):
            raise ValueError(f"number overflow parsing '{text}'")
        return v

    with open(path, encoding="utf-8") as f:
        return json.load(f, object_pairs_hook=no_duplicates, parse_float=finite)


def pointer(error):
    return "/" + "/".join(str(p).replace("~", "~0").replace("/", "~1") for p in error.absolute_path)


def problems(validator, path):
    """Schema (or parse) errors of one file, as 'pointer: message' strings."""
    try:
        doc = load(path)
    except (ValueError, RecursionError) as e:  # JSONDecodeError and UnicodeDecodeError are ValueErrors
        return [f"not loadable: {type(e).__name__}: {str(e)[:100]}"]
    return [f"{pointer(e)}: {e.message}" for e in sorted(validator.iter_errors(doc), key=lambda e: list(e.path))]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", required=True, help="repository root")
    args = parser.parse_args()
    try:
        import jsonschema
    except ImportError:
        print("validate_schema.py: python3-jsonschema is missing (apt-get install python3-jsonschema)")
        return 1

    schema = load(os.path.join(args.root, "docs", "shot.schema.json"))
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    if cls.__name__ != "Draft202012Validator":
        print(f"validate_schema.py: expected a draft 2020-12 validator, got {cls.__name__}")
        return 1
    validator = cls(schema)

    failures = 0
    good = sorted(glob.glob(os.path.join(args.root, "examples", "*", "*.json")))
    good += sorted(glob.glob(os.path.join(args.root, "tests", "scenes", "*.json")))
    for path in good:
        errs = problems(validator, path)
        rel = os.path.relpath(path, args.root)
        print(("ok    " if not errs else "FAIL  ") + rel)
        for e in errs:
            print(f"        {e}")
        failures += bool(errs)

    bad = sorted(glob.glob(os.path.join(args.root, "tests", "scenes", "bad", "*.json")))
    for path in bad:
        name = os.path.basename(path)
        errs = problems(validator, path)
        rel = os.path.relpath(path, args.root)
        if name in LOADER_ONLY:
            ok = not errs
            print(("ok    " if ok else "FAIL  ") + rel + " (schema-valid; only the loader sees its error)")
            if not ok:
                for e in errs:
                    print(f"        {e}")
        else:
            ok = bool(errs)
            print(("ok    " if ok else "FAIL  ") + rel + (f" (rejected: {errs[0]})" if ok else " was accepted"))
        failures += not ok

    if len(good) < 5 or len(bad) < 10:
        print(f"validate_schema.py: found only {len(good)} good and {len(bad)} bad shots")
        failures += 1
    print(f"{len(good)} good and {len(bad)} bad shots checked, {failures} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
