import sys

from boomplan.cli.main import main

sys.exit(main())
