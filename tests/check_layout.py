#!/usr/bin/python3
"""Layout rules of the source tree (docs/architecture.md, "Layout rules").

Fails, naming the file and line, when
  - a public header (include/reef/, outside include/reef/private/) includes a
    reef/private/ header;
  - PetscOptionsSetValue or PetscOptionsInsertString appears in src/, tools/,
    examples/ or bench/ (options come from the command line and .opts files);
  - a function in src/, include/, tools/ or examples/ is longer than 150 lines
    (signature, template line included, to closing brace; lambdas are part of
    the function that holds them);
  - examples/tutorials/ex5.cpp is longer than 300 lines;
  - docs/architecture.md is missing or longer than 200 lines;
  - the CMake files of tests/ do not give some test each of the labels unit,
    physics and mpi (and, with --build DIR, `ctest --print-labels` there does
    not list them).

usage: check_layout.py [ROOT] [--build DIR] [--self-test]
"""
import os
import re
import subprocess
import sys

MAX_FUNCTION = 150
MAX_EX5 = 300
MAX_ARCH = 200
LABELS = ("unit", "physics", "mpi")
CXX_EXT = (".cpp", ".hpp", ".h", ".c", ".cc", ".cxx", ".hh", ".inl")


# --------------------------------------------------------------------------
# C++ text with comments (and optionally string and character literals)
# blanked out; newlines are kept, so offsets map to the same lines.

def _blank(s):
    return re.sub(r"[^\n]", " ", s)


def _literal(text, i, q, strings, out):
    """An ordinary string or character literal opened by q at i (to its closing q or the line's
    end), its body blanked when `strings`; returns the index after it."""
    n = len(text)
    j = i + 1
    while j < n and text[j] != q and text[j] != "\n":
        j += 2 if text[j] == "\\" else 1
    j = min(j, n - 1)
    body = text[i + 1:j]
    out.append(q + (_blank(body) if strings else body) + (text[j] if j > i else ""))
    return j + 1


def strip_cxx(text, strings=True, preprocessor=True):
    """Comments -> spaces; with strings, the contents of string and character
    literals -> spaces (the quotes stay); with preprocessor, directive lines
    (and their continuations) -> spaces."""
    out = []
    i, n = 0, len(text)
    line_start = True  # only whitespace since the last newline
    while i < n:
        c = text[i]
        nxt = text[i + 1] if i + 1 < n else ""
        if c == "\n":
            out.append(c)
            i += 1
            line_start = True
            continue
        if line_start and c == "#" and preprocessor:
            j = i
            while j < n:  # to the end of the directive, continuations and comments included
                if text[j] == "\\" and j + 1 < n and text[j + 1] == "\n":
                    j += 2
                elif text[j] == "/" and j + 1 < n and text[j + 1] == "*":
                    k = text.find("*/", j + 2)
                    j = n if k < 0 else k + 2
                elif text[j] == "/" and j + 1 < n and text[j + 1] == "/":
                    k = text.find("\n", j)
                    j = n if k < 0 else k
                elif text[j] == "\n":
                    break
                else:
                    j += 1
            out.append(_blank(text[i:j]))
            i = j
            continue
        if not c.isspace():
            line_start = False
        if c == "/" and nxt == "/":
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(_blank(text[i:j]))
            i = j
            continue
        if c == "/" and nxt == "*":
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(_blank(text[i:j]))
            i = j
            continue
        if c == '"':
            # raw string: R"delim( ... )delim", with an optional u8/u/U/L prefix
            m = re.search(r"(?:\b|(?<=[^A-Za-z0-9_]))(?:u8|u|U|L)?R$", text[max(0, i - 3):i])
            if m and (i - len(m.group(0)) == 0 or not (text[i - len(m.group(0)) - 1].isalnum() or text[i - len(m.group(0)) - 1] == "_")):
                k = text.find("(", i + 1)
                delim = text[i + 1:k] if k >= 0 else ""
                if k >= 0 and len(delim) <= 16 and not re.search(r"[\s()\\]", delim):
                    end = text.find(")" + delim + '"', k + 1)
                    end = n if end < 0 else end + len(delim) + 2
                    body = text[i + 1:end - 1]
                    out.append('"' + (_blank(body) if strings else body) + '"')
                    i = end
                    continue
            i = _literal(text, i, '"', strings, out)
            continue
        if c == "'":
            prev = text[i - 1] if i > 0 else ""
            if prev.isalnum() or prev == "_":
                # a digit separator (1'000), unless prev ends a prefix as L'x', u8'x'
                m = re.search(r"(?<![A-Za-z0-9_])(?:u8|u|U|L)$", text[max(0, i - 3):i])
                if not m:
                    out.append(c)
                    i += 1
                    continue
            i = _literal(text, i, "'", strings, out)
            continue
        out.append(c)
        i += 1
    return "".join(out)


# --------------------------------------------------------------------------
# Function definitions by brace matching.

_KEYWORD_CALLS = {"decltype", "alignas", "alignof", "sizeof", "noexcept", "__attribute__", "__declspec",
                  "static_assert", "requires", "if", "for", "while", "switch", "catch", "return"}


def _strip_template_prefix(h):
    """h without leading `template <...>` clauses (and `[[...]]` attributes)."""
    while True:
        h = h.lstrip()
        m = re.match(r"\[\[.*?\]\]", h, re.S)
        if m:
            h = h[m.end():]
            continue
        m = re.match(r"template\s*<", h)
        if not m:
            return h
        depth, paren, j = 1, 0, m.end()
        while j < len(h) and depth:
            ch = h[j]
            if ch in "([":
                paren += 1
            elif ch in ")]":
                paren -= 1
            elif ch == "<" and not paren:
                depth += 1
            elif ch == ">" and not paren:
                depth -= 1
            j += 1
        h = h[j:]


def _top_level_paren(h):
    """Offset of the first '(' at angle/paren depth 0 that is not a keyword's, or -1."""
    depth = 0
    for m in re.finditer(r"[()]", h):
        if m.group(0) == "(":
            if depth == 0:
                before = h[:m.start()].rstrip()
                w = re.search(r"([A-Za-z_]\w*)$", before)
                if not (w and w.group(1) in _KEYWORD_CALLS):
                    return m.start()
            depth += 1
        else:
            depth = max(0, depth - 1)
    return -1


def _function_name(h):
    m = re.search(r"((?:[A-Za-z_~][\w]*\s*(?:<[^(){};]*?>)?\s*::\s*)*operator\s*(?:\(\s*\)|[^\s(]+))\s*\(", h)
    if m:
        return re.sub(r"\s+", "", m.group(1))
    p = _top_level_paren(h)
    if p < 0:
        return None
    m = re.search(r"((?:[A-Za-z_~]\w*\s*(?:<[^(){};]*?>)?\s*::\s*)*~?[A-Za-z_]\w*)\s*(?:<[^(){};]*>)?\s*$", h[:p])
    return re.sub(r"\s+", "", m.group(1)) if m else None


def _classify(header):
    """'function', 'scope' (namespace, class, ...: its braces hold definitions) or
    'data' for the brace that follows header at namespace or class scope."""
    h = _strip_template_prefix(header)
    if re.match(r"(inline\s+)?namespace\b", h) or re.match(r'extern\s*"', h):
        return "scope", None
    if re.match(r"(typedef\s+)?(class|struct|union)\b", h) or re.match(r"enum\b", h):
        return "scope", None
    m = re.match(r"[^=]*?([A-Za-z_]\w*)\s*=\s*\[[^\]]*\]", h)
    if m:  # a lambda held in a variable: a function of that name
        return "function", m.group(1)
    if _top_level_paren(h) >= 0:
        name = _function_name(h)
        if name:
            return "function", name
    return ("scope" if "=" not in h else "data"), None


def find_functions(text):
    """[(name, first line, last line)] of the function definitions in C++ text
    (comments, literals and directives already blanked by strip_cxx)."""
    line_of = []
    ln = 1
    for ch in text:
        line_of.append(ln)
        if ch == "\n":
            ln += 1
    line_of.append(ln)

    funcs = []
    stack = []  # kinds of the open braces: 'scope', 'data', 'function', 'block'
    header_start = 0  # offset after the last ';', '{' or '}' at scope level
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        in_function = any(k == "function" for k in stack)
        if ch == ";" and not in_function:
            header_start = i + 1
        elif ch == "{":
            if in_function or (stack and stack[-1] == "data"):
                stack.append("block")
            else:
                header = text[header_start:i]
                # a brace-initialised member in a constructor's initialiser list: part of the header
                if re.search(r"\)\s*(?:noexcept\s*)?:", header) and re.search(r"[,:]\s*[A-Za-z_][\w:]*\s*(?:<[^;{}]*>)?\s*$", header) \
                        and _classify(header)[0] == "function":
                    depth, j = 1, i + 1
                    while j < n and depth:
                        depth += {"{": 1, "}": -1}.get(text[j], 0)
                        j += 1
                    i = j
                    continue
                kind, name = _classify(header)
                stack.append(kind)
                if kind == "function":
                    s = header_start
                    while s < i and text[s].isspace():
                        s += 1
                    m = re.match(r"(?:(?:public|protected|private)\s*:(?!:)\s*)+", text[s:i])
                    if m:  # an access label before the definition is not part of it
                        s += m.end()
                    funcs.append([name, line_of[s], None, len(stack)])
                header_start = i + 1
        elif ch == "}":
            if stack:
                kind = stack.pop()
                if kind == "function":
                    for f in reversed(funcs):
                        if f[2] is None and f[3] == len(stack) + 1:
                            f[2] = line_of[i]
                            break
            if not any(k == "function" for k in stack):
                header_start = i + 1
        i += 1
    return [(f[0], f[1], f[2]) for f in funcs if f[2] is not None]


# --------------------------------------------------------------------------
# The rules.

def rel(root, p):
    return os.path.relpath(p, root)


def walk(root, sub, exts=None):
    base = os.path.join(root, sub)
    for d, dirs, files in os.walk(base):
        dirs[:] = sorted(x for x in dirs if not x.startswith("."))
        for f in sorted(files):
            if exts is None or f.endswith(exts):
                yield os.path.join(d, f)


def read(p):
    with open(p, encoding="utf-8", errors="replace") as f:
        return f.read()


def rule_private_includes(root):
    bad = []
    pub = os.path.join(root, "include", "reef")
    priv = os.path.join(pub, "private") + os.sep
    for p in walk(root, os.path.join("include", "reef"), CXX_EXT):
        if p.startswith(priv):
            continue
        code = strip_cxx(read(p), strings=False, preprocessor=False)
        for ln, line in enumerate(code.split("\n"), 1):
            m = re.match(r'\s*#\s*include\s*[<"](reef/private/[^>"]+)[>"]', line)
            if m:
                bad.append(f"{rel(root, p)}:{ln}: public header includes the private header {m.group(1)} "
                           "(hold private state behind a forward-declared struct or pointer)")
    return bad


def rule_options_set(root):
    bad = []
    for sub in ("src", "tools", "examples", "bench"):
        for p in walk(root, sub):
            try:
                text = read(p)
            except OSError:
                continue
            if "\0" in text:
                continue
            code = strip_cxx(text, strings=True) if p.endswith(CXX_EXT) else text
            for ln, line in enumerate(code.split("\n"), 1):
                for m in re.finditer(r"\b(PetscOptionsSetValue|PetscOptionsInsertString)\b", line):
                    bad.append(f"{rel(root, p)}:{ln}: {m.group(1)} in {sub}/: options are given on the command line "
                               "or in share/options/*.opts, and read by the objects' SetFromOptions")
    return bad


def long_functions(path, limit=MAX_FUNCTION):
    code = strip_cxx(read(path))
    return [(name, a, b) for name, a, b in find_functions(code) if b - a + 1 > limit]


def rule_function_length(root):
    bad = []
    for sub in ("src", "include", "tools", "examples"):
        for p in walk(root, sub, CXX_EXT):
            for name, a, b in long_functions(p):
                bad.append(f"{rel(root, p)}:{a}: function {name} is {b - a + 1} lines (lines {a}-{b}); "
                           f"the limit is {MAX_FUNCTION}: split it into functions of their own")
    return bad


def rule_file_length(root, relpath, limit, what):
    p = os.path.join(root, relpath)
    if not os.path.isfile(p):
        return [f"{relpath}:1: missing ({what})"]
    n = len(read(p).splitlines())
    if n > limit:
        return [f"{relpath}:{limit + 1}: {n} lines; the limit is {limit} ({what})"]
    return []


def cmake_labels(root):
    """{label: first 'file:line'} of the labels the CMake files give tests."""
    found = {}
    files = list(walk(root, "tests")) + list(walk(root, "cmake"))
    files = [p for p in files if os.path.basename(p) == "CMakeLists.txt" or p.endswith(".cmake")]
    for p in files:
        text = re.sub(r"#[^\n]*", lambda m: " " * len(m.group(0)), read(p))
        # LABELS arguments up to the next keyword or ')': reef_gtest(... LABELS unit ...),
        # reef_labels(LABELS mpi TESTS ...), set_tests_properties(... PROPERTIES LABELS "a;b")
        for m in re.finditer(r"\bLABELS\b([^)]*)", text):
            args = m.group(1)
            stop = re.search(r"\b(TESTS|PHYSICS|SLOW|SOURCES|LIBS|ENVIRONMENT|TIMEOUT|PROCESSORS|DEPENDS)\b", args)
            if stop:
                args = args[:stop.start()]
            for w in re.findall(r'[A-Za-z_][\w]*', args.replace(";", " ")):
                found.setdefault(w, f"{rel(root, p)}:{text[:m.start()].count(chr(10)) + 1}")
        for m in re.finditer(r"set\(\s*T_LABELS\s+([^)]*)\)", text):  # a function's default labels
            for w in re.findall(r"[A-Za-z_]\w*", m.group(1)):
                found.setdefault(w, f"{rel(root, p)}:{text[:m.start()].count(chr(10)) + 1}")
    return found


def rule_labels(root, build):
    bad = []
    found = cmake_labels(root)
    for lab in LABELS:
        if lab not in found:
            bad.append(f"tests/CMakeLists.txt:1: no test is given the label '{lab}' in tests/ or cmake/ "
                       f"(`ctest --print-labels` must list {', '.join(LABELS)})")
    if build:
        cache = os.path.join(build, "CMakeCache.txt")
        excl = re.search(r"^REEF_TESTS_EXCLUDE:\w+=(.*)$", read(cache), re.M) if os.path.isfile(cache) else None
        if excl and excl.group(1).strip():
            print(f"note: {build} leaves test folders out (REEF_TESTS_EXCLUDE={excl.group(1).strip()}); "
                  "the labels are checked in the CMake files only")
            return bad
        try:
            r = subprocess.run(["ctest", "--print-labels"], cwd=build, capture_output=True, text=True, timeout=120)
            listed = {ln.strip() for ln in r.stdout.splitlines()}
            for lab in LABELS:
                if lab not in listed:
                    bad.append(f"{build}:1: `ctest --print-labels` does not list '{lab}'")
        except (OSError, subprocess.TimeoutExpired) as e:
            bad.append(f"{build}:1: `ctest --print-labels` could not run: {e}")
    return bad


# --------------------------------------------------------------------------
# The scanner on small cases with a known answer.

SELF_TESTS = [
    # (code, expected [(name, first, last)])
    ("int f(int a)\n{\n  return a;\n}\n", [("f", 1, 4)]),
    ('void g()\n{\n  const char *s = "}}}{";\n  char c = \'{\';\n  // }\n  /* } */\n}\n', [("g", 1, 7)]),
    ('void r()\n{\n  auto s = R"x(})x";\n  int k = 1\'000;\n}\n', [("r", 1, 5)]),
    ("template <class E>\nvoid K(const E &e)\n{\n  auto l = [&](int i) {\n    return i;\n  };\n}\n", [("K", 1, 7)]),
    ("namespace a {\nnamespace {\nstruct S {\n  double x{1};\n  int m() const { return 1; }\n};\n}\nint S2::n(int)\n{\n  return 0;\n}\n}\n",
     [("m", 5, 5), ("S2::n", 8, 11)]),
    ("struct T : B {\npublic:\n  T(int a) : B(a), v_{a, 2}, w_(3)\n  {\n    v_[0] = 1;\n  }\n  std::vector<int> v_;\n};\n", [("T", 3, 6)]),
    ("template <class E, class = void>\nstruct H : std::false_type {};\ntemplate <class E>\nstruct H<E, std::void_t<decltype(std::declval<E>().f())>> : std::true_type {};\n"
     "inline double q(int)\n{\n  return 0;\n}\n", [("q", 5, 8)]),
    ("#define M(x) { x }\nstatic const int t[] = {1, 2};\nbool operator==(const A &, const A &)\n{\n  return true;\n}\n", [("operator==", 3, 6)]),
    ('extern "C" {\nint c(void)\n{\n  return 0;\n}\n}\nauto L = [](int a) {\n  return a;\n};\n', [("c", 2, 5), ("L", 7, 9)]),
]


def self_test():
    bad = []
    for code, want in SELF_TESTS:
        got = find_functions(strip_cxx(code))
        if got != want:
            bad.append(f"check_layout.py:1: scanner self-test failed on\n{code}\n  expected {want}\n  got      {got}")
    return bad


def main(argv):
    root, build, only_self = None, None, False
    args = list(argv)
    while args:
        a = args.pop(0)
        if a == "--build":
            build = args.pop(0)
        elif a == "--self-test":
            only_self = True
        else:
            root = a
    root = os.path.abspath(root or os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    bad = self_test()
    if only_self:
        print("\n".join(bad) if bad else "scanner self-test: ok")
        return 1 if bad else 0
    rules = [
        ("public headers include no private header", rule_private_includes(root)),
        ("no PetscOptionsSetValue/PetscOptionsInsertString in src, tools, examples, bench", rule_options_set(root)),
        (f"functions of at most {MAX_FUNCTION} lines", rule_function_length(root)),
        (f"examples/tutorials/ex5.cpp at most {MAX_EX5} lines",
         rule_file_length(root, "examples/tutorials/ex5.cpp", MAX_EX5, "a scene is an object, the tutorial is short")),
        (f"docs/architecture.md present, at most {MAX_ARCH} lines",
         rule_file_length(root, "docs/architecture.md", MAX_ARCH, "the architecture page is kept short")),
        ("labels unit, physics, mpi", rule_labels(root, build)),
    ]
    if bad:
        rules.insert(0, ("scanner self-test", bad))
    failed = 0
    for title, msgs in rules:
        print(f"{'FAIL' if msgs else 'ok  '} {title}")
        for m in msgs:
            print(f"  {m}")
        failed += bool(msgs)
    print(f"{failed} of {len(rules)} rules fail" if failed else "every layout rule holds")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
