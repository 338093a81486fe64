# Snapshots are never written by a plain test run (no .snap.new files in the working tree);
# re-bless on purpose with INSTA_UPDATE=always (see the README).
behavior:
  update: "no"
