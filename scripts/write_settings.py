#!/usr/bin/python3
"""Writes what the pipeline's settings declaration (core/src/pipeline/settings.cpp) gives: the group
files configs/SECTION/default.yaml and the reference tables in docs/settings.md, for the sections
curiosity, skills, evaluation and output. Run after adding or changing a setting:

  scripts/write_settings.py [build/bin/skillab]

The tests DefaultGroups.FilesAreWhatTheDeclarationWrites and
DefaultGroups.ReferenceTablesInDocsAreTheDeclarations fail until it has run."""
import pathlib
import re
import subprocess
import sys

SECTIONS = ["curiosity", "skills", "evaluation", "output"]
root = pathlib.Path(__file__).resolve().parent.parent
skillab = sys.argv[1] if len(sys.argv) > 1 else str(root / "build" / "bin" / "skillab")


def settings(*args):
    return subprocess.run([skillab, "settings", *args], check=True, capture_output=True,
                          text=True).stdout


doc_path = root / "docs" / "settings.md"
doc = doc_path.read_text()
for section in SECTIONS:
    (root / "configs" / section / "default.yaml").write_text(settings(section))
    # The table under the section's heading: its lines up to the first one that is not a row.
    heading = "## `%s`\n\n" % section
    match = re.search(re.escape(heading) + r"(?:\|.*\n)*", doc)
    if not match:
        sys.exit("docs/settings.md has no heading %r" % heading.strip())
    doc = doc[:match.start()] + heading + settings(section, "--reference") + doc[match.end():]
doc_path.write_text(doc)
