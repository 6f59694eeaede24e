"""Packs build/ecmaps/ into the add-on zip: one folder `ecmaps/` as Blender expects."""
import os
import sys
import zipfile


def main(pkg_dir: str, zip_path: str) -> None:
    tmp = zip_path + ".tmp"
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for root, dirs, files in os.walk(pkg_dir):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__")
            for name in sorted(files):
                path = os.path.join(root, name)
                z.write(path, os.path.join("ecmaps", os.path.relpath(path, pkg_dir)))
    os.replace(tmp, zip_path)  # never leave a half-written zip behind


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
