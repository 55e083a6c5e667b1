#!/usr/bin/env python3
"""Replace the text between a doc's `<!-- KEY START -->` and `<!-- KEY END -->` markers.

    python3 tests/scenes/replace_table.py DOC TABLE_FILE [KEY]

KEY defaults to TABLE. The update-*-doc.sh scripts use it to write their generated tables.
"""
import sys

doc, table = sys.argv[1], open(sys.argv[2]).read().strip()
key = sys.argv[3] if len(sys.argv) > 3 else "TABLE"
text = open(doc).read()
start, end = f"<!-- {key} START -->", f"<!-- {key} END -->"
a, b = text.index(start) + len(start), text.index(end)
open(doc, "w").write(text[:a] + "\n" + table + "\n" + text[b:])
