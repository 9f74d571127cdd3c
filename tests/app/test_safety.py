"""Safe by default: localhost binding, the FE token, the bounded queue, cancel, the user store.

Issue 18 item 7: the app must not let anyone who reaches it change everyone's models. Each rule
has a test here: ``csrom app`` binds localhost and passes the token by environment; in remote
mode the Run FE button is refused without the token; the per-user bound refuses a third job;
any active job can be cancelled from the page; the other pages write nothing; a real FE job
from the app with the default folders leaves the repository's ``git status`` unchanged.
"""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from csrom import paths
from csrom.cli import build_parser
from csrom.dashboard import access, config, jobs, launch

from .test_pages import PAGES, page

REMOTE = "0.0.0.0"
TOKEN = "s3cret-token-for-tests"
LOCAL = access.user_key(None)
OTHER = access.user_key("192.0.2.7")
QUERY = {"diameter_um": 45.0, "particle_temperature_K": 473.0, "velocity_m_s": 600.0}


# ---------------------------------------------------------------- csrom app: address, token


def test_csrom_app_binds_localhost_unless_told(monkeypatch):
    args = build_parser().parse_args(["app"])
    assert (args.address, args.fe_token) == ("localhost", None)
    args = build_parser().parse_args(["app", "--address", REMOTE, "--fe-token", TOKEN])
    assert (args.address, args.fe_token) == (REMOTE, TOKEN)
    assert "--server.address localhost" in " ".join(launch.command(8600, headless=True))
    seen = {}

    def call(cmd, env=None):
        seen.update(cmd=cmd, env=env)
        return 0

    monkeypatch.setattr(launch.subprocess, "call", call)
    monkeypatch.delenv(access.TOKEN_ENV, raising=False)
    a = build_parser().parse_args(["app", "--headless"])
    assert a.func(a) == 0
    assert seen["cmd"][seen["cmd"].index("--server.address") + 1] == "localhost"
    assert seen["env"][access.ADDRESS_ENV] == "localhost" and access.TOKEN_ENV not in seen["env"]
    a = build_parser().parse_args(["app", "--address", REMOTE, "--fe-token", TOKEN, "--headless"])
    assert a.func(a) == 0
    # the token travels in the environment, never on the Streamlit command line
    assert TOKEN not in " ".join(seen["cmd"]) and seen["env"][access.TOKEN_ENV] == TOKEN
    assert seen["env"][access.ADDRESS_ENV] == REMOTE
    monkeypatch.setenv(access.TOKEN_ENV, TOKEN)  # the variable works as well as the flag
    assert launch.main(["--address", REMOTE, "--headless"]) == 0
    assert seen["env"][access.TOKEN_ENV] == TOKEN


def test_csrom_app_bad_token_and_address(monkeypatch, capsys):
    monkeypatch.setattr(launch.subprocess, "call", lambda *a, **k: 0)
    monkeypatch.delenv(access.TOKEN_ENV, raising=False)
    assert launch.main(["--fe-token", "short", "--headless"]) == 2
    err = capsys.readouterr().err
    assert "--fe-token" in err and "at least 8 characters" in err and "short" not in err
    assert launch.main(["--address", " ", "--headless"]) == 2
    assert "--address" in capsys.readouterr().err
    monkeypatch.setenv(access.TOKEN_ENV, "has space inside")
    assert launch.main(["--headless"]) == 2
    assert "$CSROM_FE_TOKEN" in capsys.readouterr().err


def test_access_rules():
    for a in ("localhost", "127.0.0.1", "127.1.2.3", "::1", "[::1]", "LOCALHOST"):
        assert access.is_loopback(a), a
    for a in (None, "", "0.0.0.0", "::", "192.168.1.10", "example.org"):
        assert not access.is_loopback(a), a
    local = access.fe_access("localhost", None)
    assert local.enabled and not local.remote and local.allows(None, None)
    off = access.fe_access(REMOTE, None)
    assert off.remote and not off.enabled and "--fe-token" in off.reason
    assert not off.allows(TOKEN, None)
    on = access.fe_access(None, TOKEN)  # no address known: every interface, remote
    assert on.remote and on.needs_token
    assert on.allows(TOKEN, TOKEN) and not on.allows("wrong-token", TOKEN)
    assert not on.allows(None, TOKEN) and not on.allows("", TOKEN)
    assert access.user_key("192.0.2.7") == OTHER != LOCAL and "192" not in OTHER


def test_queue_refusal_per_user_and_in_total():
    def act(user):
        return {"id": uuid.uuid4().hex, "state": "running", "job": {"user": user}}

    assert access.queue_refusal([act(LOCAL)], LOCAL) is None
    mine = [act(LOCAL)] * access.MAX_ACTIVE_PER_USER
    assert "at most 2 per user" in access.queue_refusal(mine, LOCAL)
    assert access.queue_refusal(mine, OTHER) is None
    full = [act(access.user_key(f"192.0.2.{i}")) for i in range(access.MAX_ACTIVE_TOTAL)]
    assert "at most 6 in all" in access.queue_refusal(full, OTHER)


# ---------------------------------------------------------------- the queue with real workers


@pytest.fixture
def held_queue(tmp_path):
    """A job folder root whose FE queue lock is held: submitted workers wait as queued."""
    import fcntl
    import os

    runs = tmp_path / "runs"
    runs.mkdir()
    fd = os.open(runs / jobs.QUEUE_LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    fcntl.flock(fd, fcntl.LOCK_EX)
    yield runs
    for st in jobs.active_jobs(runs):  # never let a test job reach FE
        jobs.cancel(st["folder"])
    os.close(fd)


def _wait_message(folder, start: str, limit_s: float = 60.0) -> dict:
    t0 = time.perf_counter()
    while not (st := jobs.status(folder)).get("message", "").startswith(start):
        assert time.perf_counter() - t0 < limit_s, st
        time.sleep(0.2)
    return st


def test_per_user_bound_refuses_a_third_job_and_cancel_works(held_queue, tmp_path):
    store = tmp_path / "store"
    a, b = (jobs.submit(QUERY, ["dr"], None, held_queue, store, store / "m") for _ in "ab")
    for f in (a, b):  # the workers wait for the queue lock the test holds
        assert _wait_message(f, "waiting for the FE queue")["state"] == "queued"
    with pytest.raises(jobs.QueueFull) as err:
        jobs.submit(QUERY, ["dr"], None, held_queue, store, store / "m")
    assert "at most 2 per user" in err.value.allowed
    assert len(list(held_queue.glob("*/job.json"))) == 2  # nothing was created
    # another user still has room; then cancel works on every active job, queued or not
    c = jobs.submit(QUERY, ["dr"], None, held_queue, store, store / "m", user=OTHER)
    assert jobs.status(c)["job"]["user"] == OTHER
    for f in (a, b, c):
        assert jobs.cancel(f)
        assert jobs.status(f)["state"] == "cancelled"
    assert jobs.active_jobs(held_queue) == []
    jobs.submit(QUERY, ["dr"], None, held_queue, store, store / "m")  # room again
    assert not (store / "results").exists()  # no FE ran


def test_the_worker_gets_no_token(monkeypatch, held_queue, tmp_path):
    monkeypatch.setenv(access.TOKEN_ENV, TOKEN)
    seen = {}
    real = subprocess.Popen

    def popen(cmd, **kw):
        seen["env"] = kw.get("env")
        return real(cmd, **kw)

    monkeypatch.setattr(jobs.subprocess, "Popen", popen)
    jobs.submit(QUERY, ["dr"], None, held_queue, tmp_path / "s", tmp_path / "m")
    assert seen["env"] is not None and access.TOKEN_ENV not in seen["env"]


# ---------------------------------------------------------------- the Run FE page (AppTest)


@pytest.fixture
def fake_jobs(clean_env, tmp_path):
    """``make(user, state)``: an active job folder whose "worker" is a sleeping process. A job
    the page submits gets a sleeping worker too: these tests never run FE."""
    procs = []
    runs = tmp_path / "app_runs"
    real = subprocess.Popen

    def popen(cmd, **kw):
        procs.append(real(["sleep", "300"], start_new_session=True))
        return procs[-1]

    clean_env.setattr(jobs.subprocess, "Popen", popen)

    def make(user: str, state: str = "running") -> Path:
        proc = real(["sleep", "300"], start_new_session=True)
        procs.append(proc)
        folder = runs / f"20990101-000000-{uuid.uuid4().hex[:6]}"
        folder.mkdir(parents=True)
        job = {"id": folder.name, "query": QUERY, "outputs": ["dr"], "user": user}
        jobs.write_json(folder / jobs.JOB_FILE, dict(job, resolutions={"dr": 8}))
        st = {"state": state, "message": "test job", "run_started": time.time()}
        jobs.write_json(folder / jobs.STATUS_FILE, st)
        (folder / "pid").write_text(str(proc.pid))
        return folder

    yield make
    for p in procs:
        p.kill()
        p.wait()


def _run_button(at):
    return next(b for b in at.button if b.label == "Run FE now")


def test_remote_without_a_configured_token_fe_is_disabled(shared_store, clean_env):
    clean_env.setenv(access.ADDRESS_ENV, REMOTE)
    at = page("run")
    assert _run_button(at).disabled
    assert any("--fe-token" in i.value and "read-only" in i.value for i in at.info)
    assert not at.text_input  # no token to type: there is none


def test_remote_button_is_refused_without_the_token(shared_store, clean_env, monkeypatch):
    clean_env.setenv(access.ADDRESS_ENV, REMOTE)
    clean_env.setenv(access.TOKEN_ENV, TOKEN)
    calls = []

    def submit(*args, **kw):
        calls.append((args, kw))
        folder = config.app_runs_dir() / "accepted"
        folder.mkdir(parents=True, exist_ok=True)
        jobs.write_json(folder / jobs.STATUS_FILE, {"state": "failed", "message": "test"})
        return folder

    monkeypatch.setattr(jobs, "submit_app_job", submit)
    at = page("run")
    _run_button(at).click().run()
    assert not at.exception and any("Refused" in e.value for e in at.error) and not calls
    at.text_input(key="csrom_fe_token").input("wrong-token-value").run()
    _run_button(at).click().run()
    assert any("Refused" in e.value for e in at.error) and not calls
    at.text_input(key="csrom_fe_token").input(TOKEN).run()
    _run_button(at).click().run()
    assert not at.exception and len(calls) == 1
    assert not any("Refused" in e.value for e in at.error)


def test_local_page_has_no_token_input(shared_store):
    at = page("run")
    assert not at.text_input and not _run_button(at).disabled


def test_page_refuses_a_third_job_of_the_same_user(shared_store, fake_jobs):
    fake_jobs(LOCAL)
    fake_jobs(LOCAL, state="queued")
    at = page("run")
    _run_button(at).click().run()
    assert not at.exception
    assert any("at most 2 per user" in e.value for e in at.error)
    assert len(jobs.list_jobs(config.app_runs_dir())) == 2


def test_any_active_job_can_be_cancelled_from_the_page(shared_store, fake_jobs):
    mine, theirs = fake_jobs(LOCAL), fake_jobs(OTHER)
    at = page("run")
    keys = {b.key for b in at.button if b.label == "Cancel"}
    assert keys == {f"cancel_{mine.name}", f"cancel_{theirs.name}"}
    assert any("another user" in m.value for m in at.markdown)
    at.button(key=f"cancel_{theirs.name}").click().run()
    assert not at.exception, [e.value for e in at.exception]
    assert jobs.status(theirs)["state"] == "cancelled"
    assert jobs.status(mine)["state"] == "running"
    assert {b.key for b in at.button if b.label == "Cancel"} == {f"cancel_{mine.name}"}


def test_remote_cancel_needs_the_token(shared_store, fake_jobs, clean_env):
    clean_env.setenv(access.ADDRESS_ENV, REMOTE)
    clean_env.setenv(access.TOKEN_ENV, TOKEN)
    job = fake_jobs(OTHER)
    at = page("run")
    assert at.button(key=f"cancel_{job.name}").disabled
    at.text_input(key="csrom_fe_token").input(TOKEN).run()
    at.button(key=f"cancel_{job.name}").click().run()
    assert jobs.status(job)["state"] == "cancelled"


def _digest(*folders: Path) -> dict:
    out = {}
    for folder in folders:
        for p in sorted(folder.rglob("*")) if folder.is_dir() else []:
            if p.is_file():
                out[str(p)] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def test_the_other_pages_write_nothing(shared_store, clean_env, tmp_path):
    """Served remotely without a token, every page but Run FE only reads: the store, the
    models, the user store and the job folders are byte for byte the same after each."""
    clean_env.setenv(access.ADDRESS_ENV, REMOTE)
    watched = (shared_store, tmp_path)
    before = _digest(*watched)
    for name in PAGES:
        page(name)
        assert _digest(*watched) == before, name


# ---------------------------------------------------------------- a real job, default folders


def _git_status(repo: Path) -> set[str] | None:
    if shutil.which("git") is None:
        return None
    out = subprocess.run(
        ["git", "-C", str(repo), "status", "--porcelain", "--untracked-files=all"],
        capture_output=True,
        text=True,
    )
    return set(out.stdout.splitlines()) if out.returncode == 0 else None


def _wait_done(folder: Path, limit_s: float) -> dict:
    t0 = time.perf_counter()
    while jobs.status(folder)["state"] in jobs.ACTIVE:
        assert time.perf_counter() - t0 < limit_s, jobs.status(folder)
        time.sleep(0.5)
    st = jobs.status(folder)
    assert st["state"] == "done", (st, (folder / jobs.LOG_FILE).read_text())
    return st


def _default_folders(env, user: Path) -> None:
    for k in ("CSROM_DATA", "CSROM_MODELS", "CSROM_APP_RUNS"):
        env.delenv(k, raising=False)
    env.setenv("CSROM_USER_DATA", str(user))
    env.setenv("CSROM_DASHBOARD_REFIT_RESTARTS", "0")


def _check_job(folder: Path, shipped: Path, user: Path) -> None:
    st = _wait_done(folder, 600)
    assert st["result"]["retrained"], st["result"]
    assert folder.parent == user / "app_runs"
    job = st["job"]
    assert Path(job["data_root"]) == user.resolve()
    assert [Path(p) for p in job["lower"]] == [shipped.resolve()]
    assert Path(job["models_dir"]) == (user / "models").resolve()
    assert len(list((user / "results" / "dr").glob("*.parquet"))) == 1
    assert (user / "models" / paths.MODEL_FILE).is_file()
    assert paths.default_models_dir() == user / "models"  # the user's models are read now


def test_app_job_with_default_folders_leaves_the_shipped_store_alone(
    tiny_store_template, clean_env, tmp_path
):
    """A real R/5 FE job submitted as the page does, the shipped store being a copy of the
    tiny store in the working directory: the run and the refit land in the user store, the
    shipped store and the repository's working tree are unchanged."""
    cwd = tmp_path / "work"
    shipped = cwd / "training_data"
    shutil.copytree(tiny_store_template, shipped)
    clean_env.chdir(cwd)
    user = tmp_path / "user"
    _default_folders(clean_env, user)
    before, git_before = _digest(shipped), _git_status(paths.REPO)
    folder = jobs.submit_app_job(QUERY, ["dr"], None)
    _check_job(folder, shipped, user)
    assert _digest(shipped) == before
    if git_before is not None:
        assert _git_status(paths.REPO) - git_before == set()


@pytest.mark.slow
def test_app_job_leaves_git_status_clean(clean_env, tmp_path):
    """The same with the repository's own shipped store and models (R/8 DR run, refit on the
    shipped runs): ``git status --porcelain`` of the checkout is unchanged."""
    repo = paths.REPO
    git_before = _git_status(repo)
    if git_before is None or not (repo / "training_data" / "models" / paths.MODEL_FILE).is_file():
        pytest.skip("needs git and a checkout with its shipped store")
    clean_env.chdir(repo)
    user = tmp_path / "user"
    _default_folders(clean_env, user)
    shipped = repo / "training_data"
    before = _digest(shipped)
    folder = jobs.submit_app_job(dict(QUERY, diameter_um=41.3, velocity_m_s=612.0), ["dr"], None)
    assert jobs.status(folder)["job"]["resolutions"] == {"dr": 8}
    _check_job(folder, shipped, user)
    assert _digest(shipped) == before
    assert _git_status(repo) - git_before == set()


def test_no_streamlit_outside_the_ui_modules():
    """The logic modules this change added import no Streamlit (only ui-modules do)."""
    code = "import csrom.dashboard.access, csrom.dashboard.jobs, csrom.dashboard.runs, sys; "
    code += "sys.exit('streamlit' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
