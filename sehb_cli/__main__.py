from sehb_cli.cli import main

main()
