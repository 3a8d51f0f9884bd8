# A composite GitHub Action: install redarm from this repository and check the design
# files a change touches (requirements on their figures of merit), with SARIF annotations
# on the design files themselves.
#
#   - uses: actions/checkout@v4
#     with: { fetch-depth: 0 }
#   - uses: OWNER/redarm@main
#     with: { files: "designs/**/*.yaml" }
#   - uses: github/codeql-action/upload-sarif@v3
#     if: always()
#     with: { sarif_file: redarm.sarif }
name: redarm check
description: Check robot design files (requirements on workspace figures of merit) with redarm
inputs:
  files:
    description: Glob of the design files to consider (only those the change touches are checked)
    default: "**/*.yaml"
  base:
    description: Git ref to diff against (default the pull request's base, else HEAD~1)
    default: ""
  strict:
    description: Count requirements whose margin lies within the error estimate as failed
    default: "false"
  sarif:
    description: Where to write the SARIF log
    default: redarm.sarif
runs:
  using: composite
  steps:
    - name: Install redarm
      shell: bash
      run: cargo install --locked --path "${{ github.action_path }}" --root "$RUNNER_TEMP/redarm"
    - name: Check the touched design files
      shell: bash
      env:
        FILES: ${{ inputs.files }}
        BASE: ${{ inputs.base }}
        STRICT: ${{ inputs.strict }}
        SARIF: ${{ inputs.sarif }}
      run: |
        set -euo pipefail
        base="${BASE:-${GITHUB_BASE_REF:+origin/$GITHUB_BASE_REF}}"
        base="${base:-HEAD~1}"
        mapfile -t changed < <(git diff --name-only --diff-filter=d "$base" -- "$FILES" | grep -E '\.(ya?ml|urdf)$' || true)
        if [ "${#changed[@]}" -eq 0 ]; then echo "no design files changed"; exit 0; fi
        flags=(--sarif "$SARIF")
        if [ "$STRICT" = "true" ]; then flags+=(--strict); fi
        "$RUNNER_TEMP/redarm/bin/redarm" check "${flags[@]}" "${changed[@]}"
