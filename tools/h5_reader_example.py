#!/usr/bin/python3
"""Read a drivebench run file (HDF5, layout in components/common/record/LAYOUT.md) with h5py.

Debian's /usr/bin/python3 has h5py (python3-h5py); a pyenv python3 may not.

    tools/h5_reader_example.py run.h5                      # list tables, fields, attributes
    tools/h5_reader_example.py run.h5 drive0/measurements  # print the first rows of a table
"""
import sys

import h5py


def tables(f):
    """Group paths that hold field datasets, sorted."""
    found = []
    f.visititems(lambda name, obj: found.append(name) if isinstance(obj, h5py.Group)
                 and any(isinstance(v, h5py.Dataset) for v in obj.values()) else None)
    return sorted(found)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    # swmr=True also opens a file that a SWMR writer is still writing, or that a killed one
    # left behind (count no more rows than f["flushed_rows"] says); other tools need the copy
    # `drivebench recover FILE` writes (never `h5clear -s` without --increment: it cuts the file).
    with h5py.File(sys.argv[1], "r", swmr=True) as f:
        if "drivebench_layout" not in f.attrs:
            sys.exit(f"{sys.argv[1]}: not a drivebench file")
        for key in ("drivebench_version", "start_time", "host", "hosts", "qos_profiles"):
            if key in f.attrs:
                print(f"{key}: {f.attrs[key]}")
        if len(sys.argv) == 2:
            for t in tables(f):
                g = f[t]
                print(f"{t}: {next(iter(g.values())).shape[0]} rows, attributes {dict(g.attrs)}")
                for name, d in g.items():
                    print(f"  {name:16s} {str(d.dtype):8s} [{d.attrs.get('unit', '')}] "
                          f"{d.attrs.get('description', '')}")
            return
        g = f[sys.argv[2]]
        columns = {name: d[:10] for name, d in g.items()}  # d[:] would read the whole column
        print(",".join(columns))
        for row in zip(*columns.values()):
            # Fixed-length string fields (drive0/events: node, text) come back as bytes.
            print(",".join(v.decode() if isinstance(v, bytes) else str(v) for v in row))


if __name__ == "__main__":
    main()
