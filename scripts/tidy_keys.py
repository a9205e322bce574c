#!/usr/bin/env python3
"""The input key of each file scripts/tidy checks: what clang-tidy's verdict on
the file depends on, hashed.

A key is the SHA-256 of: the clang-tidy version, .clang-tidy, the file's
compile flags (the checkout's path replaced, so that every clone gives the
same key) and the file preprocessed with those flags keeping comments and
macro definitions (-E -C -dD -P: the file and every header it includes, as
the compiler sees them, NOLINT comments and macros included). The same key
means the same input to clang-tidy, so the same findings: scripts/tidy skips
a file whose key it has already seen pass (.ci/tidy-clean) and re-checks
every file whose key changed, by an edit of its own or of any header it
includes, of the flags, the config, the tool or a system header.

Usage: tidy_keys.py ROOT COMPILE_COMMANDS TIDY_VERSION FILE...
Prints "KEY PATH" per file, PATH relative to ROOT, in the order given. A file
that does not preprocess gets the key "none" (never cached: clang-tidy then
reports why it fails).
"""
import concurrent.futures
import hashlib
import json
import os
import shlex
import subprocess
import sys


def compile_arguments(entry):
    if "arguments" in entry:
        return list(entry["arguments"])
    return shlex.split(entry["command"])


def preprocess_arguments(arguments):
    """The compile command less its output and dependency-file options, as a
    preprocessing command that keeps comments and macro definitions."""
    out = []
    skip = False
    for a in arguments:
        if skip:
            skip = False
            continue
        if a in ("-o", "-MF", "-MT", "-MQ"):
            skip = True
            continue
        if a in ("-c", "-MD", "-MMD"):
            continue
        out.append(a)
    return out[:1] + ["-E", "-C", "-dD", "-P"] + out[1:]


def key_of(root, entry, common):
    arguments = compile_arguments(entry)
    flags = " ".join(preprocess_arguments(arguments)[1:]).replace(root, "<root>")
    try:
        text = subprocess.run(preprocess_arguments(arguments),
                              cwd=entry["directory"], check=True,
                              stdout=subprocess.PIPE,
                              stderr=subprocess.DEVNULL).stdout
    except (subprocess.CalledProcessError, OSError):
        return "none"
    h = hashlib.sha256()
    h.update(common)
    h.update(flags.encode())
    h.update(b"\0")
    h.update(text.replace(root.encode(), b"<root>"))
    return h.hexdigest()


def main():
    root, database, tidy_version = sys.argv[1:4]
    root = os.path.realpath(root)
    files = sys.argv[4:]
    with open(database) as f:
        entries = {os.path.realpath(os.path.join(e["directory"], e["file"])): e
                   for e in json.load(f)}
    with open(os.path.join(root, ".clang-tidy"), "rb") as f:
        common = tidy_version.encode() + b"\0" + f.read() + b"\0"
    paths = [os.path.realpath(os.path.join(root, p)) for p in files]

    def one(path):
        entry = entries.get(path)
        return "none" if entry is None else key_of(root, entry, common)

    jobs = int(os.environ.get("TIDY_JOBS", "2"))
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        keys = list(pool.map(one, paths))
    for key, path in zip(keys, paths):
        print(key, os.path.relpath(path, root))


if __name__ == "__main__":
    main()
