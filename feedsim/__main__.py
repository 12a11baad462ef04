from feedsim.cli import main

raise SystemExit(main())
