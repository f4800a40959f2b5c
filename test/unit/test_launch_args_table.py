"""docs/architecture.md's table of where each farm.launch argument ends up is the one
tools/launch_args_table.py reads from the launch files now (issue 19 item 6)."""
import subprocess
import sys

from farmbot_rosplan import paths


def test_the_architecture_page_holds_the_table_the_launch_files_give():
    table = subprocess.run([sys.executable, str(paths.PACKAGE_ROOT / "tools" / "launch_args_table.py")],
                           capture_output=True, text=True, check=True).stdout
    page = (paths.PACKAGE_ROOT / "docs" / "architecture.md").read_text()
    assert table in page, "docs/architecture.md: paste the output of tools/launch_args_table.py"
    assert "| `planner_time_limit` | `rosplan_planner_interface/~planner_time_limit`, " \
           "`app_controller/~planner_time_limit` |" in table
