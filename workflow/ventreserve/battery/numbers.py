"""The battery stage's one ledger file: ``results/numbers/battery.json``.

The P42A fit and the GOTION fade are separate rules (a new P42A file must not rerun the
fade analysis), each writing its own records; this merges them into the stage ledger the
paper stage gathers (``results/numbers/<stage>.json``).
"""

from __future__ import annotations

from .. import ledger
from ..logs import stage_logger


def run_stage(params, input, output, log_path):
    with stage_logger("battery_numbers", log_path) as log:
        records = []
        for path in input.numbers:
            part = ledger.read_stage_numbers(path)
            log.info("%s: %d records", path, len(part))
            records += [ledger.NumberRecord(**r) for r in part]
        ledger.write_stage_numbers(output.numbers, records)  # refuses duplicate keys
        log.info("wrote %s (%d records)", output.numbers, len(records))
