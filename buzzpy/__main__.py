import sys

from buzzpy.cli.main import main

sys.exit(main())
