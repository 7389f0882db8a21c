# A CI workflow (GitHub Actions syntax) that gates every design in configs/ on each change.
# Copy to .github/workflows/ in the repository that holds the design specs.
name: brake designs
on: [push, pull_request]
jobs:
  sehb-check:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - run: python -m pip install sehb   # or: python -m pip install path/to/sehb
      - run: sehb check configs/ --jobs 2 --junit sehb-report.xml
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: sehb-report
          path: sehb-report.xml
