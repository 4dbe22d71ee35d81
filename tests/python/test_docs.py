"""Every relative link, image and backticked repository path of README.md and docs/ names a file
or directory that exists, every section a link names after it (`[model.md](model.md), "Random
streams"`) is a heading of that page, every docs/ page that code, comments or docstrings cite
exists, and neither the pages nor the code cite the project's issue tracker by number.

A link is `[text](target)` or `![alt](target)` outside code; its target is resolved against the
page's own directory and must lie inside the repository (an `#anchor` part is dropped; http(s),
mailto and bare anchors are not checked). A backticked path is an inline code span that is
nothing but a path under one of the repository's top folders (`src/...`, `docs/...`,
`scripts/...`, `tests/...`, ...), resolved against the repository root; spans with placeholders
(`<target>`, `*`, `FILE`) are not paths. The pages of docs/history/ describe code as it was, so
their backticked paths are not checked; their links are. A section named after a link must be a
heading of the linked page, whole or up to a colon, comma or parenthesis. Needs nothing but the
repository: no build, no package.
"""

from __future__ import annotations

import pathlib
import re

REPO = pathlib.Path(__file__).resolve().parents[2]

# Top folders of the repository whose paths pages quote in backticks.
TOP_FOLDERS = ("src", "include", "docs", "scripts", "tests", "tools", "python", "bench",
               "examples", "fuzz", "cmake", ".ci")

FENCE = re.compile(r"^\s*(```|~~~)")
CODE_SPAN = re.compile(r"(`+)(.+?)\1")
LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
PATH_SPAN = re.compile(r"^(?:%s)/[A-Za-z0-9_.+\-/]*$" % "|".join(re.escape(t) for t in TOP_FOLDERS))
# "issue 15", "Issue 5.", "issues 4 and 14", "issue #3", "issue-4": the tracker's numbers, which
# a reader of the repository cannot follow. An upstream project's own issues are cited by name
# ("marzer/tomlplusplus #190"), which this does not match.
ISSUE_NUMBER = re.compile(r"\bissues?[ -]#?[0-9]+", re.IGNORECASE)
EXTERNAL = re.compile(r"^(?:[a-z][a-z0-9+.\-]*:|#)", re.IGNORECASE)


def pages(repo: pathlib.Path) -> list[pathlib.Path]:
    """README.md and every Markdown page under docs/, in a fixed order."""
    found = [repo / "README.md"] if (repo / "README.md").is_file() else []
    return found + sorted((repo / "docs").rglob("*.md"))


def broken_references(repo: pathlib.Path, page: pathlib.Path) -> list[str]:
    """`page:line: kind 'target' ...` for every link, image or backticked path of the page
    whose target does not exist."""
    problems = []
    check_paths = page.relative_to(repo).parts[:2] != ("docs", "history")
    in_fence = False
    for number, line in enumerate(page.read_text(encoding="utf-8").splitlines(), start=1):
        if FENCE.match(line):
            in_fence = not in_fence
            continue
        if in_fence:
            continue
        where = f"{page.relative_to(repo)}:{number}"
        for span in CODE_SPAN.finditer(line):
            text = span.group(2).strip()
            if check_paths and PATH_SPAN.match(text) and not (repo / text).exists():
                problems.append(f"{where}: backticked path '{text}': no such file or directory "
                                f"in the repository")
        # A link's text may hold code spans; blank their contents so that brackets in code are
        # not read as links, keeping the spans' place.
        prose = CODE_SPAN.sub(lambda m: m.group(1) + "x" * len(m.group(2)) + m.group(1), line)
        for link in LINK.finditer(prose):
            target = link.group(1)
            if EXTERNAL.match(target):
                continue
            path = target.split("#", 1)[0]
            if not path:
                continue
            kind = "image" if link.group(0).startswith("!") else "link"
            resolved = (page.parent / path).resolve()
            if not resolved.is_relative_to(repo.resolve()):
                problems.append(f"{where}: {kind} '{target}': outside the repository (a fresh "
                                f"clone has no such file; quote the path in backticks)")
            elif not resolved.exists():
                problems.append(f"{where}: {kind} '{target}': no such file or directory "
                                f"(resolved against {page.parent.relative_to(repo)}/)")
    return problems


# A link to a page followed by the name of one of its sections: `[p](p.md), "Heading"`,
# `[p](p.md) ("Heading")` or `[p](p.md): "Heading"`, across a line break too.
SECTION_REF = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*([^)\s#]+\.md)\s*\)"
                         r"\s*(?:,|:)?\s*\(?\s*\"([^\"]+)\"")
HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*#*\s*$")


def headings(page: pathlib.Path) -> set[str]:
    """The page's headings, as written (backticks and all), outside code blocks."""
    found, in_fence = set(), False
    for line in page.read_text(encoding="utf-8").splitlines():
        if FENCE.match(line):
            in_fence = not in_fence
        elif not in_fence and (m := HEADING.match(line)):
            found.add(m.group(1))
    return found


def names_heading(section: str, heading: str) -> bool:
    """Whether a reference names the heading: the whole of it, or its part before a colon, a
    comma or a parenthesis ("Portable maths" for "Portable maths: unstuck's own sin, cos and
    log1p", "The check" for "The check (`arena_problems`)")."""
    rest = heading[len(section):] if heading.startswith(section) else None
    return rest is not None and (rest == "" or rest[0] in ":," or rest.startswith(" ("))


def missing_sections(repo: pathlib.Path, page: pathlib.Path) -> list[str]:
    """`page:line: section 'S' of 'target': ...` for every section a link names that its page
    does not have (links to missing pages are broken_references' to report)."""
    text = page.read_text(encoding="utf-8")
    problems = []
    for m in SECTION_REF.finditer(text):
        target, section = m.group(1), " ".join(m.group(2).split())
        path = page.parent / target
        if EXTERNAL.match(target) or not path.is_file():
            continue
        if not any(names_heading(section, h) for h in headings(path)):
            line = text.count("\n", 0, m.start(2)) + 1
            problems.append(f"{page.relative_to(repo)}:{line}: section '{section}' of "
                            f"'{target}': no such heading there")
    return problems


def test_every_section_a_link_names_is_a_heading_of_its_page():
    problems = [p for page in pages(REPO) for p in missing_sections(REPO, page)]
    assert not problems, "missing sections:\n" + "\n".join(problems)


def test_the_section_check_finds_a_missing_heading(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "model.md").write_text(
        "# Model\n\n## Random streams\n\n## Seeds of trials\n\n### The check (`problems`)\n\n"
        "```\n# Not a heading\n```\n")
    (tmp_path / "README.md").write_text(
        '[model](docs/model.md), "Random streams"; [model](docs/model.md) ("Random\n'
        'streams"); [model](docs/model.md), "Not a heading"\n'
        '[model](docs/model.md): "Seeds" and [gone](docs/gone.md), "Anything"\n'
        '[model](docs/model.md), "The check" and [model](docs/model.md), "The"\n')
    assert missing_sections(tmp_path, tmp_path / "README.md") == [
        "README.md:2: section 'Not a heading' of 'docs/model.md': no such heading there",
        "README.md:3: section 'Seeds' of 'docs/model.md': no such heading there",
        "README.md:4: section 'The' of 'docs/model.md': no such heading there",
    ]


UPSTREAM = re.compile(r"[A-Za-z0-9_.+\-]+/[A-Za-z0-9_.+\-]+\s+$")


def issue_numbers(repo: pathlib.Path, path: pathlib.Path) -> list[str]:
    """`path:line: 'issue N'` for every citation of an issue by its number, but an upstream
    repository's, named just before it ("marzer/tomlplusplus issues #190 and #295")."""
    return [f"{path.relative_to(repo)}:{number}: '{m.group(0)}'"
            for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1)
            for m in ISSUE_NUMBER.finditer(line) if not UPSTREAM.search(line[:m.start()])]


def test_no_page_cites_an_issue_number():
    found = [p for page in pages(REPO) for p in issue_numbers(REPO, page)]
    assert not found, ("issue numbers (say what the issue asked, or link the page that has it):\n"
                       + "\n".join(found))


def test_the_issue_number_check_finds_each_form(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "README.md").write_text(
        "# Arena families (issue 15)\nfuzzing. (Issue 5.) and issues 4 and 14\n"
        "the issue-4 figure, issue #3; upstream marzer/tomlplusplus issues #190 and #295; the "
        "issue's target\n")
    assert issue_numbers(tmp_path, tmp_path / "README.md") == [
        "README.md:1: 'issue 15'", "README.md:2: 'Issue 5'", "README.md:2: 'issues 4'",
        "README.md:3: 'issue-4'", "README.md:3: 'issue #3'"]


def test_every_link_image_and_path_in_the_docs_exists():
    problems = [p for page in pages(REPO) for p in broken_references(REPO, page)]
    assert not problems, "missing targets:\n" + "\n".join(problems)


def test_the_check_finds_each_kind_of_missing_target(tmp_path):
    (tmp_path / "docs" / "history").mkdir(parents=True)
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "here.cpp").write_text("")
    (tmp_path / "docs" / "there.md").write_text("# there\n")
    (tmp_path / "docs" / "figure.png").write_bytes(b"")
    (tmp_path / "README.md").write_text(
        "[ok](docs/there.md) [ok, anchor](docs/there.md#there) [web](https://example.org/x)\n"
        "[anchor only](#top) `src/here.cpp` `src/<name>.cpp` `DIR/missing.toml`\n"
        "[gone](docs/gone.md)\n"
        "![missing figure](docs/figures/missing.png)\n"
        "`src/missing.cpp` and `[not a link](nowhere.md)`\n"
        "```sh\n"
        "[in a code block](nowhere.md) `src/in_a_code_block.cpp`\n"
        "```\n")
    (tmp_path / "docs" / "page.md").write_text(
        "[up](../README.md) ![fig](figure.png) [`code` in text](there.md)\n"
        "[wrong dir](docs/there.md) [outside](../../elsewhere/spec.md)\n")
    (tmp_path / "docs" / "history" / "old.md").write_text(
        "`src/removed_long_ago.cpp` [page](../there.md) [gone](../gone.md)\n")

    problems = [p for page in pages(tmp_path) for p in broken_references(tmp_path, page)]

    assert problems == [
        "README.md:3: link 'docs/gone.md': no such file or directory (resolved against ./)",
        "README.md:4: image 'docs/figures/missing.png': no such file or directory "
        "(resolved against ./)",
        "README.md:5: backticked path 'src/missing.cpp': no such file or directory in the "
        "repository",
        "docs/history/old.md:1: link '../gone.md': no such file or directory "
        "(resolved against docs/history/)",
        "docs/page.md:2: link 'docs/there.md': no such file or directory "
        "(resolved against docs/)",
        "docs/page.md:2: link '../../elsewhere/spec.md': outside the repository (a fresh clone "
        "has no such file; quote the path in backticks)",
    ]


# The source, build and script files whose comments, docstrings and messages cite docs/ pages.
CODE_FOLDERS = ("src", "include", "python", "tests", "tools", "bench", "scripts", "examples",
                "fuzz", "cmake", ".ci")
CODE_SUFFIXES = {".cpp", ".hpp", ".inl", ".inc", ".h", ".py", ".pyi", ".sh", ".txt", ".cmake",
                 ".toml", ".dict", ""}
DOC_CITATION = re.compile(r"\bdocs/[A-Za-z0-9_.+\-/]*\.md\b")


def code_files(repo: pathlib.Path) -> list[pathlib.Path]:
    roots = [repo / f for f in CODE_FOLDERS if (repo / f).is_dir()]
    found = [p for root in roots for p in sorted(root.rglob("*"))
             if p.is_file() and p.suffix in CODE_SUFFIXES and "corpus" not in p.parts]
    return found + [p for p in (repo / "CMakeLists.txt", repo / "pyproject.toml") if p.is_file()]


def missing_cited_pages(repo: pathlib.Path, files: list[pathlib.Path]) -> list[str]:
    problems = []
    for path in files:
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        for number, line in enumerate(text.splitlines(), start=1):
            for m in DOC_CITATION.finditer(line):
                if not (repo / m.group(0)).is_file():
                    problems.append(f"{path.relative_to(repo)}:{number}: '{m.group(0)}': no "
                                    f"such page")
    return problems


def test_every_docs_page_the_code_cites_exists():
    files = [f for f in code_files(REPO) if f != pathlib.Path(__file__).resolve()]
    problems = missing_cited_pages(REPO, files)
    assert not problems, "pages cited but missing:\n" + "\n".join(problems)


def test_the_citation_check_finds_a_missing_page(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "model.md").write_text("# Model\n")
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "a.cpp").write_text(
        '// docs/model.md, "Arena"\n"scenario file (docs/scenario.md). ..."\n')
    (tmp_path / "src" / "b.py").write_text('"""See docs/model.md and docs/spec/gone.md."""\n')
    assert missing_cited_pages(tmp_path, code_files(tmp_path)) == [
        "src/a.cpp:2: 'docs/scenario.md': no such page",
        "src/b.py:1: 'docs/spec/gone.md': no such page",
    ]


def test_no_code_cites_an_issue_number():
    files = [f for f in code_files(REPO) if f != pathlib.Path(__file__).resolve()]
    found = []
    for path in files:
        try:
            found += issue_numbers(REPO, path)
        except UnicodeDecodeError:
            continue
    assert not found, ("issue numbers in code or comments (say what the issue asked, or cite the "
                       "doc page that has it):\n" + "\n".join(found))
