# Sourced (from the repository root) by the packaging scripts: sets `version`, the
# project's (project() in CMakeLists.txt), and `deb_version`, the Debian package's (the
# top of packaging/debian/changelog: that version, then the Debian revision). They must
# agree; a release bumps both.
version=$(sed -n 's/^ *VERSION \([0-9.]*\)$/\1/p' CMakeLists.txt | head -1)
deb_version=$(dpkg-parsechangelog -l packaging/debian/changelog -S Version)
if [ -z "$version" ]; then
  echo "CMakeLists.txt: no project VERSION found" >&2
  exit 1
fi
if [ "${deb_version%-*}" != "$version" ]; then
  echo "packaging/debian/changelog: version $deb_version does not start with the project's" \
       "$version (CMakeLists.txt); add a changelog entry" >&2
  exit 1
fi
