"""``python -m csrom.campaign run|status FILE ...`` (same as ``csrom campaign ...``)."""

import sys

if __name__ == "__main__":
    from csrom.campaign.cli import main

    sys.exit(main())
