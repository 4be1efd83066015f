import sys

from uav_agent.process import main

if __name__ == "__main__":
    sys.exit(main())
