"""Pack the FMU archive (called by build.sh).

The archive is written deterministically (fixed timestamps, sorted entries)
and only when its content changes, so re-running build.sh is idempotent.
"""
from __future__ import annotations

import argparse
import io
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree

_FIXED_DATE = (2020, 1, 1, 0, 0, 0)


def deterministic_zip(entries: dict[str, bytes], date_time: tuple = _FIXED_DATE) -> bytes:
    """The bytes of a zip of ``entries`` (name -> bytes): sorted, fixed timestamps and
    permissions, deflated, so that the same entries always give the same bytes (FMUs, the
    SSP archive)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=date_time)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            archive.writestr(info, entries[name])
    return buffer.getvalue()


def listed_source_files(model_description: Path) -> set[str]:
    """Names of every <SourceFiles>/<File> in the model description."""
    root = ElementTree.parse(model_description).getroot()
    return {f.get("name", "") for f in root.iter("File")}


def build_archive(model_description: Path, binary: Path, documentation: Path,
                  sources: list[Path], platform: str = "linux64") -> bytes:
    """The bytes of the .fmu zip: model description, binary, sources, docs."""
    listed = listed_source_files(model_description)
    present = {s.name for s in sources}
    if len(present) != len(sources):  # sources/ is flat: fmu/src/{common,plant,controller} meet there
        twice = sorted({s.name for s in sources if [t.name for t in sources].count(s.name) > 1})
        raise SystemExit(f"packaging: two sources named {', '.join(twice)}: sources/ is flat")
    missing = listed - present
    if missing:
        raise SystemExit(f"packaging: <SourceFiles> lists {sorted(missing)} but they were not given")
    identifier = binary.stem
    entries: dict[str, bytes] = {
        "modelDescription.xml": model_description.read_bytes(),
        f"binaries/{platform}/{identifier}.so": binary.read_bytes(),
        "documentation/index.html": documentation.read_bytes(),
    }
    for source in sources:
        entries[f"sources/{source.name}"] = source.read_bytes()
    return deterministic_zip(entries)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--model-description", type=Path, required=True)
    parser.add_argument("--binary", type=Path, required=True)
    parser.add_argument("--documentation", type=Path, required=True)
    parser.add_argument("--sources", type=Path, nargs="+", required=True)
    parser.add_argument("--platform", default="linux64")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    data = build_archive(args.model_description, args.binary, args.documentation,
                         args.sources, args.platform)
    if args.out.exists() and args.out.read_bytes() == data:
        return 0
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_bytes(data)
    print(f"[build] wrote {args.out} ({len(data)} bytes)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
