from bnet.cli import main

raise SystemExit(main())
