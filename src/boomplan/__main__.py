import sys

from boomplan.cli import main

sys.exit(main())
