#!/bin/bash
# The committed DBC must be what drivers/can/gen_dbc.py writes for the defaults.
set -euo pipefail
here="$(cd "$(dirname "$0")/../can" && pwd)"
diff -u "$here/ema_coils.dbc" <(/usr/bin/python3 "$here/gen_dbc.py") && echo "ema_coils.dbc is up to date"
