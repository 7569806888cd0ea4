"""rviz_check: loads an rviz config in a real rviz, waits until every display reports OK, screenshots it.

For CONFIG (an .rviz file) a real ``rviz::VisualizationFrame`` (Debian's python3-rviz) is
created, the config loaded and the frame shown; then rviz runs until every enabled display's
status is ``Ok`` or ``--timeout`` seconds have passed, a screenshot of the screen is written to
``--screenshots/<config name>.png`` and the status of every display is reported. Without a
``DISPLAY`` an Xvfb server is started for the run (``xvfb`` package), so it works headless.

Exit status 0 when every display reported Ok, 1 otherwise (the offending displays and their
status messages are printed). With --json the last line printed is the JSON object
``{"config", "ok", "screenshot", "displays": [{"name", "class", "level", "messages"}]}``.
A ROS master must be running (``ROS_MASTER_URI``); rviz subscribes like any node. One config per
run: Ogre's resources cannot be created twice in one process.
"""
import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

LEVELS = ("Ok", "Warn", "Error")


def start_xvfb():
    """An Xvfb server on a free display number; returns the process (DISPLAY is set)."""
    read, write = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "1600x1000x24", "-nolisten", "tcp"],
                              pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write)
    with os.fdopen(read) as pipe:
        number = pipe.readline().strip()
    if not number:
        raise RuntimeError("Xvfb did not start (is the xvfb package installed?)")
    os.environ["DISPLAY"] = f":{number}"
    return server


def display_statuses(group):
    """(name, class, level, messages) of every enabled display, recursing into display groups."""
    found = []
    for index in range(group.numDisplays()):
        display = group.getDisplayAt(index)
        if not display.isEnabled():
            continue
        if display.getClassId() == "rviz/Group":
            found += display_statuses(display)
            continue
        level, messages = "Ok", []
        for child in (display.childAt(i) for i in range(display.numChildren())):
            name = child.getName()
            if name.startswith("Status: "):
                level = name[len("Status: "):]
                messages = [f"{child.childAt(k).getName()}: {child.childAt(k).getValue()}"
                            for k in range(child.numChildren())]
        found.append({"name": display.getName(), "class": display.getClassId(), "level": level,
                      "messages": messages})
    return found


class RvizCheck:
    """A QApplication with one real rviz frame."""

    def __init__(self, timeout, screenshots):
        from python_qt_binding.QtWidgets import QApplication
        self.app = QApplication(["rviz_check"])
        self.timeout, self.screenshots = timeout, screenshots

    def check(self, config_path):
        from rviz import bindings as rviz
        frame = rviz.VisualizationFrame()
        frame.setSplashPath("")
        frame.initialize()
        config, reader = rviz.Config(), rviz.YamlConfigReader()
        reader.readFile(config, str(config_path))
        if reader.error():
            raise RuntimeError(f"{config_path}: not a readable rviz config: {reader.errorMessage()}")
        frame.load(config)
        frame.resize(1600, 1000)
        frame.show()
        root = frame.getManager().getRootDisplayGroup()
        deadline = time.monotonic() + self.timeout
        while True:
            self.app.processEvents()
            displays = display_statuses(root)
            ok = bool(displays) and all(d["level"] == "Ok" for d in displays)
            if ok or time.monotonic() > deadline:
                break
            time.sleep(0.05)
        for _ in range(20):  # a few more frames so the screenshot shows the latest data
            self.app.processEvents()
            time.sleep(0.05)
        self.screenshots.mkdir(parents=True, exist_ok=True)
        screenshot = self.screenshots / f"{Path(config_path).stem}.png"
        self.app.primaryScreen().grabWindow(0).save(str(screenshot))
        return {"config": str(config_path), "ok": ok, "screenshot": str(screenshot), "displays": displays}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("config", metavar="CONFIG", type=Path, help="an .rviz file")
    parser.add_argument("--timeout", type=float, default=30.0, help="s to wait for every display to be Ok")
    parser.add_argument("--screenshots", type=Path, default=Path("rviz_screenshots"), help="folder for the PNGs")
    parser.add_argument("--json", action="store_true", help="end with one JSON line: the result")
    args = parser.parse_args(argv)
    if not args.config.is_file():
        parser.error(f"no such config: {args.config}")
    server = start_xvfb() if not os.environ.get("DISPLAY") else None
    try:
        import rospy
        rospy.init_node("rviz_check", anonymous=True, disable_signals=True)
        result = RvizCheck(args.timeout, args.screenshots).check(args.config)
        print(f"{'OK  ' if result['ok'] else 'FAIL'} {result['config']} -> {result['screenshot']}")
        for display in result["displays"]:
            detail = "" if display["level"] == "Ok" else "  (" + "; ".join(display["messages"]) + ")"
            print(f"     {display['level']:<5} {display['name']} [{display['class']}]{detail}")
        if args.json:
            print(json.dumps(result))
        code = 0 if result["ok"] else 1
    except Exception as error:  # noqa: BLE001 - reported, then the hard exit below
        print(f"rviz_check: {error}", file=sys.stderr)
        code = 2
    finally:
        if server is not None:
            server.kill()
            server.wait()
    # A normal interpreter exit tears Qt, Ogre and roscpp down in an order that hangs or aborts;
    # everything is printed and written, so leave at once.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    main()
