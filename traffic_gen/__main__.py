import sys

from traffic_gen.process import main

if __name__ == "__main__":
    sys.exit(main())
