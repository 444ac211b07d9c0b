"""Every README line runs as written: each command in README.md's code blocks that runs on the
bundled samples (build/... commands and the Python example), in order, in a scratch folder
holding links to samples/ and build/ (so `out/` is made fresh, as on a new clone), fails the
test on a non-zero exit. Lines on files a user has (shot.####.exr), the set-up scripts, the
interactive viewer and CMake/C++ snippets are left out, and listed.

    /usr/bin/python3 tests/readme_commands.py SOURCE_DIR BUILD_DIR
"""
import os
import re
import shlex
import subprocess
import sys
import tempfile


def code_blocks(text):
    """(language, lines) of each fenced block."""
    blocks, language, lines = [], None, None
    for line in text.splitlines():
        fence = re.match(r"^```(\w*)\s*$", line)
        if fence and lines is None:
            language, lines = fence.group(1), []
        elif fence:
            blocks.append((language, lines))
            lines = None
        elif lines is not None:
            lines.append(line)
    return blocks


def commands(lines):
    """Shell commands, continuation lines joined and comments dropped."""
    joined, current = [], ""
    for line in lines:
        if not current and (not line.strip() or line.lstrip().startswith("#")):
            continue
        current += line.rstrip("\\").rstrip() + " " if line.endswith("\\") else line
        if not line.endswith("\\"):
            joined.append(current.strip())
            current = ""
    return joined


def runnable(command):
    """Why a command is left out, or None to run it."""
    words = shlex.split(command)
    if not words[0].startswith("build/"):
        return "not a build/ command"
    if "cryptomatte-viewer" in words[0] and "--screenshot" not in words:
        return "the interactive viewer"
    if any(re.search(r"#{2,}|%0\dd|^shots?/|approved/|renders/", w) for w in words[1:]):
        return "a user's files"
    return None


def main():
    source, build = sys.argv[1], sys.argv[2]
    with open(os.path.join(source, "README.md"), encoding="utf-8") as f:
        blocks = code_blocks(f.read())
    ran, skipped, failed = 0, [], []
    with tempfile.TemporaryDirectory(prefix="readme-") as scratch:
        os.symlink(os.path.join(source, "samples"), os.path.join(scratch, "samples"))
        os.symlink(build, os.path.join(scratch, "build"))
        env = dict(os.environ, QT_QPA_PLATFORM="offscreen", PYTHONPATH=os.path.join(build, "python"))
        for language, lines in blocks:
            if language == "python":
                module = os.path.join(build, "python")
                if not os.path.isdir(module) or not any(n.startswith("cryptomatte") for n in os.listdir(module)):
                    skipped.append(("the Python example", "the Python module is not built here"))
                    continue
                result = subprocess.run(["/usr/bin/python3", "-c", "\n".join(lines)], cwd=scratch, env=env,
                                        capture_output=True, text=True)
                label = "the Python example"
            elif language in ("", "sh", "bash"):
                for command in commands(lines):
                    why = runnable(command)
                    if why:
                        skipped.append((command, why))
                        continue
                    result = subprocess.run(["bash", "-c", command], cwd=scratch, env=env, capture_output=True,
                                            text=True)
                    ran += 1
                    print(f"{'ok  ' if result.returncode == 0 else 'FAIL'} {command}")
                    if result.returncode != 0:
                        failed.append((command, result.returncode, result.stderr.strip()))
                continue
            else:
                continue
            ran += 1
            print(f"{'ok  ' if result.returncode == 0 else 'FAIL'} {label}")
            if result.returncode != 0:
                failed.append((label, result.returncode, result.stderr.strip()))
    for command, why in skipped:
        print(f"skip {command} ({why})")
    for command, code, err in failed:
        print(f"README: exit {code}: {command}\n  {err}", file=sys.stderr)
    print(f"{ran - len(failed)} passed, {len(failed)} failed")
    return 1 if failed or ran == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
