"""Reads instances.parquet with pyarrow and instances.csv with the csv module, and reports
whether they hold the same rows and values: the independent check of auger's Parquet writer.
Usage: parquet_rows.py DIR; prints JSON."""
import csv
import json
import sys

import pyarrow.parquet as pq

folder = sys.argv[1]
table = pq.read_table(f"{folder}/instances.parquet")
with open(f"{folder}/instances.csv", newline="") as f:
    rows = list(csv.DictReader(f))
columns = table.column_names
mismatches = []
data = {name: table.column(name).to_pylist() for name in columns}
for i, row in enumerate(rows):
    for name in columns:
        text, value = row[name], data[name][i]
        if text == "":
            ok = value is None
        elif isinstance(value, str):
            ok = value == text
        elif isinstance(value, int):
            ok = value == int(text)
        else:
            ok = value == float(text)
        if not ok:
            mismatches.append([i, name, text, value])
print(json.dumps({
    "rows": table.num_rows,
    "csv_rows": len(rows),
    "columns": columns,
    "csv_columns": list(rows[0].keys()) if rows else [],
    "row_groups": pq.ParquetFile(f"{folder}/instances.parquet").num_row_groups,
    "compression": pq.ParquetFile(f"{folder}/instances.parquet").metadata.row_group(0).column(0).compression,
    "mismatches": mismatches[:10],
}))
