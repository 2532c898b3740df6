"""``python -m plc.softplc``: run the soft-PLC process."""

import sys

from plc.softplc.cli import main

sys.exit(main())
