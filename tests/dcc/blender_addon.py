# blender -b --factory-startup --python-exit-code 1 --python tests/dcc/blender_addon.py -- IMPORTER.py OUTDIR
# Installed and enabled as an add-on, the importer adds File > Import > pbf output folder, and its
# operator loads the folder.
import sys

import addon_utils
import bpy

importer, folder = sys.argv[sys.argv.index("--") + 1:][:2]
bpy.ops.preferences.addon_install(filepath=importer, overwrite=True)
addon_utils.enable("pbf_import", default_set=True, handle_error=None)
entries = [f.__name__ for f in bpy.types.TOPBAR_MT_file_import._dyn_ui_initialize()]
result = bpy.ops.import_scene.pbf_folder(directory=folder)
loaded = "pbf particles" in bpy.data.objects and "pbf surface" in bpy.data.objects
print("add-on: menu entry %s, operator %s, loaded %s" % ("_menu" in entries, result, loaded))
if not ("_menu" in entries and result == {"FINISHED"} and loaded):
    sys.exit(1)
