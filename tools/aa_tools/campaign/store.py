"""The results: one SQLite file, one row per run id, written as each run finishes.

Each row is committed on its own, so an interrupted campaign keeps every run
it stored, and the primary key keeps a run from being stored twice. Columns:
run_id, seed, one per axis key, one per metric, then status (ok | exit | crash
| timeout | no_summary | lost), exit_code, stderr_tail, attempts, first_failure
(the first attempt's status and stderr when the run was retried), wall_s,
worker, finished_at and the aa-sim command that reproduces the run.
"""
from __future__ import annotations

import datetime
import json
import sqlite3

from .spec import Campaign, Run

RUN_COLUMNS = [("status", "TEXT"), ("exit_code", "INTEGER"), ("stderr_tail", "TEXT"), ("attempts", "INTEGER"),
               ("first_failure", "TEXT"), ("wall_s", "REAL"), ("worker", "TEXT"), ("finished_at", "TEXT"),
               ("command", "TEXT")]


def _q(name: str) -> str:
    return '"' + name.replace('"', '""') + '"'


class Store:
    def __init__(self, path: str, campaign: Campaign | None = None):
        self.path = path
        self.db = sqlite3.connect(path)
        self.db.execute("PRAGMA journal_mode=WAL")  # a reader (report) never blocks the campaign
        self.db.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)")
        self.db.execute("CREATE TABLE IF NOT EXISTS runs (run_id TEXT PRIMARY KEY, seed INTEGER)")
        if campaign is not None:
            self._add_columns([(k, "") for k in campaign.param_keys()] + [(m, "") for m in campaign.metrics]
                              + RUN_COLUMNS)
            self._set_meta(name=campaign.name, spec_path=campaign.path, spec=campaign.text,
                           params=json.dumps(campaign.param_keys()), metrics=json.dumps(campaign.metrics),
                           success=json.dumps(campaign.success), class_by=json.dumps(campaign.class_by))
        self.db.commit()

    def _add_columns(self, columns):
        have = {row[1] for row in self.db.execute("PRAGMA table_info(runs)")}
        for name, kind in columns:
            if name not in have:  # a resumed campaign may collect more than the first one did
                self.db.execute(f"ALTER TABLE runs ADD COLUMN {_q(name)} {kind}")

    def _set_meta(self, **values):
        self.db.executemany("INSERT OR REPLACE INTO meta VALUES (?, ?)", values.items())

    def meta(self) -> dict:
        return dict(self.db.execute("SELECT key, value FROM meta"))

    def done_ids(self) -> set:
        return {row[0] for row in self.db.execute("SELECT run_id FROM runs")}

    def add(self, run: Run, result: dict, attempts: int, first_failure: str | None, command: str) -> bool:
        """Stores a finished run; False (and nothing written) when its id is already stored."""
        row = {"run_id": run.run_id, "seed": run.seed, **run.params, **result.get("metrics", {}),
               "status": result["status"], "exit_code": result.get("exit_code"),
               "stderr_tail": result.get("stderr_tail", ""), "attempts": attempts, "first_failure": first_failure,
               "wall_s": result.get("wall_s"), "worker": result.get("worker"),
               "finished_at": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
               "command": command}
        names = ", ".join(_q(k) for k in row)
        marks = ", ".join("?" for _ in row)
        # One transaction: committed, or rolled back when Ctrl-C lands before its
        # commit, so the count of stored runs never includes an uncommitted one.
        with self.db:
            cur = self.db.execute(f"INSERT OR IGNORE INTO runs ({names}) VALUES ({marks})", list(row.values()))
        return cur.rowcount == 1

    def rows(self) -> list:
        cur = self.db.execute("SELECT * FROM runs ORDER BY rowid")
        names = [d[0] for d in cur.description]
        return [dict(zip(names, r)) for r in cur]

    def close(self):
        self.db.close()
