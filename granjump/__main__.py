import sys

from granjump.cli import main

sys.exit(main())
