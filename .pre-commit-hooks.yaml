# pre-commit (https://pre-commit.com): check design files before they are committed.
#   repos:
#     - repo: https://example.org/redarm
#       rev: main
#       hooks: [{ id: redarm-check }]
- id: redarm-check
  name: redarm check (design files and their requirements)
  description: Validate robot design files and check the requirements they state
  entry: redarm check
  language: rust
  files: \.(ya?ml|urdf)$
  exclude: ^(obstacles|designs/paths|designs/samples)/
