"""The repository explains itself: its files point at docs/ in the repository, never at documents
a reader does not have (a product spec's numbered sections, issue numbers), and every pointer
`docs/<file>.md#<anchor>` lands on a heading of that file."""

from pathlib import Path
import re
import subprocess

import pytest

REPO = Path(__file__).resolve().parents[1]

#: References to documents outside the repository. Written so that this file does not match
#: its own patterns (after each word comes a regex character, not the text it stands for).
FOREIGN = [
    re.compile(r'\bSPEC(\s+sections?\b|\s*§|\s+\d|\.md\b|\'s\b)'),
    re.compile(r'\bissues?\s*#?\d+', re.IGNORECASE),
    re.compile(r'issues/\d+'),
    re.compile(r'\(README, deviations\)'),
    re.compile(r'\.\./shared/'),
]
#: A pointer into a document of docs/, with its anchor.
POINTER = re.compile(r'docs/([\w.-]+\.md)#([\w-]+)')
HEADING = re.compile(r'^#{1,6}\s+(.+?)\s*#*\s*$')
IN_PAGE_LINK = re.compile(r'\]\(#([\w-]+)\)')


def tracked_text_files() -> dict[str, str]:
    """Path -> text of every file git tracks that is text (binary files, bags, are left out)."""
    try:
        out = subprocess.run(['git', 'ls-files', '-z'], cwd=REPO, capture_output=True,
                             check=True, timeout=60).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip('not a git checkout')
    files = {}
    for name in out.decode().split('\0'):
        path = REPO / name
        if not name or not path.is_file():
            continue
        data = path.read_bytes()
        if b'\0' in data:
            continue
        try:
            files[name] = data.decode('utf-8')
        except UnicodeDecodeError:
            continue
    return files


def slug(heading: str) -> str:
    """The anchor GitHub gives a Markdown heading: lower case, punctuation dropped, spaces
    turned into hyphens."""
    text = re.sub(r'[`*_]', '', heading).strip().lower()
    text = re.sub(r'[^\w\- ]', '', text)
    return text.replace(' ', '-')


def anchors(markdown: str) -> set[str]:
    """Every heading's anchor (fenced code blocks skipped; repeats get -1, -2, ...)."""
    found: set[str] = set()
    fenced = False
    for line in markdown.splitlines():
        if line.lstrip().startswith('```'):
            fenced = not fenced
            continue
        match = None if fenced else HEADING.match(line)
        if match:
            base = slug(match.group(1))
            name, n = base, 0
            while name in found:
                n += 1
                name = f'{base}-{n}'
            found.add(name)
    return found


def test_slug_is_githubs():
    assert slug('Lock-step') == 'lock-step'
    assert slug('JSON output') == 'json-output'
    assert slug('Where the targets (third session)') == 'where-the-targets-third-session'
    assert slug('`experiment trial`') == 'experiment-trial'
    assert anchors('# A\n## A\n```\n# not a heading\n```\n') == {'a', 'a-1'}


def test_no_file_outside_docs_points_at_a_document_the_reader_does_not_have():
    hits = []
    for name, text in tracked_text_files().items():
        if name.startswith('docs/'):
            continue
        for number, line in enumerate(text.splitlines(), 1):
            if any(p.search(line) for p in FOREIGN):
                hits.append(f'{name}:{number}: {line.strip()}')
    assert not hits, 'point at docs/design.md#<section> instead:\n' + '\n'.join(hits)


def test_every_docs_pointer_lands_on_a_heading():
    files = tracked_text_files()
    headings = {name[len('docs/'):]: anchors(text) for name, text in files.items()
                if name.startswith('docs/') and name.endswith('.md')}
    assert 'design.md' in headings
    broken = []
    for name, text in files.items():
        for number, line in enumerate(text.splitlines(), 1):
            for doc, anchor in POINTER.findall(line):
                if anchor not in headings.get(doc, ()):
                    broken.append(f'{name}:{number}: docs/{doc}#{anchor}')
    assert not broken, 'no such heading:\n' + '\n'.join(broken)


def test_in_page_links_of_the_markdown_files_land_on_a_heading():
    broken = []
    for name, text in tracked_text_files().items():
        if name.endswith('.md'):
            here = anchors(text)
            broken += [f'{name}: #{a}' for a in IN_PAGE_LINK.findall(text) if a not in here]
    assert not broken, 'no such heading:\n' + '\n'.join(broken)


def test_the_design_doc_has_the_sections_the_code_relies_on():
    sections = anchors((REPO / 'docs' / 'design.md').read_text(encoding='utf-8'))
    for name in ('contract', 'topics', 'parameters', 'json-output', 'geometry', 'controller',
                 'world', 'lock-step', 'scoring', 'determinism', 'bags', 'discovery',
                 'threat-model', 'platform', 'experiments', 'deviations'):
        assert name in sections, name
