"""Runs bake.py's main(ARGS) and, at the first progress report, sends Blender's main thread
COUNT real SIGINTs one after the other, each handled before the next is sent (as a user pressing
Ctrl-C COUNT times during the solve). Arguments: COUNT ARGS..."""

import importlib.util
import os
import signal
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_util as util  # noqa: E402

repository = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
spec = importlib.util.spec_from_file_location("bake", os.path.join(repository, "bake.py"))
bake = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bake)

count, *argv = util.arguments()
report_progress = bake.headless.ProgressPrinter.__call__
sent = []


def interrupting(printer, progress):
    report_progress(printer, progress)
    while len(sent) < int(count):
        sent.append(True)
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)
        time.sleep(0)  # a call: Python runs the handler here, before the next signal is sent


bake.headless.ProgressPrinter.__call__ = interrupting
bake.main(argv)
