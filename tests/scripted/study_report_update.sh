#!/usr/bin/env bash
# scripts/study.py report --update: the given studies replace their guidance and section in an
# existing document (by study name, whatever folder they come from), or follow the others; the
# others stay as they were, in their order, guidance without a section included, and the reproduce
# command lists each study's folder once (and the document after --doc). A document that is not a
# report is refused. Without --doc, report writes into the first study folder.
# usage: bash study_report_update.sh <caldera> <source-dir>
set -u
/usr/bin/python3 - "$2" <<'PY'
import re, sys
sys.path.insert(0, sys.argv[1] + "/scripts")
import study

def parts(names, tag, folder=lambda n: f"output/studies/{n}"):
    return ({n: folder(n) for n in names},
            {n: [f"**{n}**", "", f"guidance of {n} {tag}  "] for n in names},  # a markdown hard break
            {n: [f"## Study `{n}`", "", f"**a bold line in {n}**", "", f"table of {n} {tag}"] for n in names})

f, g, s = parts(["heat", "sand", "sand-aspect"], "old")
g["sand-dt"] = ["**sand-dt**", "", "guidance without a section"]
old = study.report_text(f, g, s)
new = study.report_text(*parts(["sand", "sand-floor"], "new", lambda n: f"output/studies/{n}-elsewhere"), old)
folders, guides, sections = study.parse_report(new)
failed = False
def expect(what, ok):
    global failed
    print(("ok: " if ok else "FAIL: ") + what)
    failed |= not ok
expect("sections in order", list(sections) == ["heat", "sand", "sand-aspect", "sand-floor"])
expect("one folder per study, the new one's where given",
       list(folders.values()) == ["output/studies/heat", "output/studies/sand-elsewhere", "output/studies/sand-aspect",
                                  "output/studies/sand-floor-elsewhere", "output/studies/sand-dt"])
expect("guidance for each, and the one without a section kept", list(guides) == ["heat", "sand", "sand-aspect", "sand-floor", "sand-dt"]
       and guides["sand-dt"][-1] == "guidance without a section")
expect("the others kept", sections["heat"][-1] == "table of heat old" and guides["sand-aspect"][-1] == "guidance of sand-aspect old  ")
expect("a bold line inside a section is not a guidance block", "**a bold line in heat**" in sections["heat"])
expect("the given replaced", sections["sand"][-1] == "table of sand new" and guides["sand"][-1] == "guidance of sand new  ")
expect("a new one follows", sections["sand-floor"][-1] == "table of sand-floor new")
expect("the old text of the replaced study is gone", "sand old" not in new)
expect("no double blank lines", "\n\n\n" not in new)
expect("an update with nothing new changes nothing", study.report_text({}, {}, {}, new) == new)
with_doc = study.report_text({}, {}, {}, new, "docs/accuracy.md")
expect("the reproduce command names --doc, which is not read as a folder",
       "--doc docs/accuracy.md\n```" in with_doc and study.parse_report(with_doc)[0] == folders)
expect("report's default document is report.md in the first study folder, figures beside it",
       study.report_paths(["/x/s1", "/x/s2"]) == ("/x/s1/report.md", "/x/s1/figures")
       and study.report_paths(["/x/s1"], "/d/a.md") == ("/d/a.md", "/d/figures"))
legacy = re.sub(r"```\n.*?\n```", "```\nscripts/study.py report-all\n```", new, count=1, flags=re.S)
expect("a report-all document gives the default folders",
       study.parse_report(legacy)[0]["sand"] == "output/studies/sand")
try:
    study.report_text({}, {}, {}, "# notes\n\nno report here\n")
    expect("a document that is not a report is refused", False)
except ValueError:
    expect("a document that is not a report is refused", True)
sys.exit(1 if failed else 0)
PY
