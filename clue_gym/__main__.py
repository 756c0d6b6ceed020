"""``python -m clue_gym`` is the ``clue-gym`` command."""

from clue_gym.cli import main

raise SystemExit(main())
