"""The package's data and docs folders (derail._data): found inside the installed package, and
holding what the studies read."""

from derail._data import DATA, DOCS


def test_the_data_folders_hold_what_the_studies_read():
    for sub in ("profiles", "vehicles", "scenarios", "records", "materials"):
        assert (DATA / sub).is_dir(), sub
    assert (DATA / "vehicles" / "shinkansen.toml").is_file()
    assert (DATA / "records" / "catalogue.toml").is_file()


def test_the_docs_ship_with_the_package():
    for page in ("api.md", "architecture.md", "model.md", "limit-curves.md"):
        assert (DOCS / page).is_file(), page
