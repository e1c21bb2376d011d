"""``python -m harness.cli`` is the ``sleigh`` command (imports the one copy of the module)."""
from harness.cli.main import main

raise SystemExit(main())
