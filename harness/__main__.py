"""``python -m harness`` is the ``sleigh`` command."""
from harness.cli.main import main

raise SystemExit(main())
