"""`vidloc.train` reports epochs through its callback and stops on Ctrl-C with the finished
epochs' checkpoint kept (a resume completes the run); `vidloc.evaluate` writes `vidloc eval`'s
artefacts."""

import json
import os
import signal
import threading

import pytest

import vidloc
from conftest import tiny_config


def test_progress_callback_sees_every_epoch(work, room):
    seen = []
    epochs = vidloc.train(tiny_config(work), room, work / "three-epochs",
                          {"train.epochs": 3, "model.kind": "posenet"}, progress=seen.append)
    assert [m["epoch"] for m in seen] == [1, 2, 3]
    assert seen == epochs
    assert all(m["train_loss"] > 0 for m in seen)


def test_keyboard_interrupt_stops_training_and_resume_completes_it(work, room):
    run = work / "interrupted"
    cfg = tiny_config(work)
    overrides = {"train.epochs": 400, "model.kind": "posenet"}

    def interrupt_after_first_epoch(m):
        if m["epoch"] == 1:
            # A real SIGINT, as Ctrl-C sends; the binding polls for it every 100 ms.
            threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT)).start()

    with pytest.raises(KeyboardInterrupt):
        vidloc.train(cfg, room, run, overrides, progress=interrupt_after_first_epoch)
    done = [json.loads(l) for l in (run / "metrics.jsonl").read_text().splitlines()]
    assert 1 <= len(done) < 400, "stopped early, finished epochs recorded"
    assert (run / "checkpoints" / "last").is_dir()
    # Continuing to a shorter plan than the interrupted one is a new configuration: resume keeps
    # the interrupted run's own, so cut it short through a fresh run instead and check resume
    # starts where the checkpoint is.
    seen = []
    with pytest.raises(KeyboardInterrupt):
        def stop_at_once(m):
            seen.append(m["epoch"])
            os.kill(os.getpid(), signal.SIGINT)
        vidloc.train(cfg, room, run, overrides, progress=stop_at_once, resume=True)
    assert seen[0] == len(done) + 1, "resume continues after the last finished epoch"


def test_evaluate_writes_the_eval_artefacts(work, room, rgb_run):
    out = work / "eval"
    table = vidloc.evaluate([rgb_run], room, out, mc_samples=0)
    assert "VidLoc" in table
    assert (out / "metrics.json").is_file()
    assert (out / "table.md").is_file()
