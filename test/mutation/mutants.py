"""mutants.py - the operator mutants of one C file, found with tree-sitter-c.

Operators (docs/verification.md, "Mutation testing"):
  boundary     < <-> <=, > <-> >=
  comparison   == <-> !=, < -> >=, <= -> >, > -> <=, >= -> <
  arithmetic   + <-> -, * <-> /, % -> *, & <-> |, ^ -> |, << <-> >>,
               the same in compound assignments, ++ <-> --
  logical      && <-> ||, !x -> x
  constant     an integer or float literal c -> (c + 1), (c - 1)
  delete       an expression statement -> ;

Left out, because their mutants say nothing about the tests: literals in
array sizes, _Static_assert, enumerators, bit-field widths and data tables
(an initializer list of more than 8 literals: an S-box entry +1 is found by
any test of the cipher, at the cost of hundreds of builds); preprocessor
lines (tree-sitter keeps a macro body as text).  A mutant is named by its
file, function, operator, the text it replaces and the replacement, and its
rank among mutants of the same name: line numbers move with every edit,
these names do not.
"""
from dataclasses import dataclass

import tree_sitter_c
from tree_sitter import Language, Parser

BINARY = {
    "<": [("boundary", "<="), ("comparison", ">=")],
    "<=": [("boundary", "<"), ("comparison", ">")],
    ">": [("boundary", ">="), ("comparison", "<=")],
    ">=": [("boundary", ">"), ("comparison", "<")],
    "==": [("comparison", "!=")],
    "!=": [("comparison", "==")],
    "+": [("arithmetic", "-")],
    "-": [("arithmetic", "+")],
    "*": [("arithmetic", "/")],
    "/": [("arithmetic", "*")],
    "%": [("arithmetic", "*")],
    "&": [("arithmetic", "|")],
    "|": [("arithmetic", "&")],
    "^": [("arithmetic", "|")],
    "<<": [("arithmetic", ">>")],
    ">>": [("arithmetic", "<<")],
    "&&": [("logical", "||")],
    "||": [("logical", "&&")],
}
COMPOUND = {"+=": "-=", "-=": "+=", "*=": "/=", "/=": "*=", "|=": "&=", "&=": "|=", "^=": "|=",
            "<<=": ">>=", ">>=": "<<="}
UPDATE = {"++": "--", "--": "++"}
TABLE_MIN = 9  # initializer lists with this many literals or more are data tables


@dataclass
class Mutant:
    file: str
    func: str
    op: str
    start: int      # byte range of the replaced text in the file
    end: int
    orig: str
    repl: str
    line: int       # 1-based
    col: int
    rank: int = 0
    stmt_line: int = 0    # first line of the statement or declaration it is in
    func_lines: tuple = ()  # first and last line of its function


    @property
    def name(self):
        return f"{self.file}:{self.func}:{self.op}:{self.orig} -> {self.repl}:{self.rank}"

    def apply(self, src: bytes) -> bytes:
        return src[:self.start] + self.repl.encode() + src[self.end:]


_PARSER = Parser(Language(tree_sitter_c.language()))


def _func_name(node):
    while node is not None and node.type != "function_definition":
        node = node.parent
    if node is None:
        return "<file>"
    d = node.child_by_field_name("declarator")
    while d is not None and d.type not in ("identifier",):
        nxt = d.child_by_field_name("declarator")
        if nxt is None:
            break
        d = nxt
    return d.text.decode() if d is not None else "<anon>"


def _stmt_and_func_lines(node):
    """The first line of node's statement (or declaration) and its function's line range:
    gcov counts a statement on its first line, and a declaration without code on none."""
    stmt, p = 0, node
    while p is not None and p.type != "function_definition":
        if not stmt and (p.type == "declaration" or
                         (p.type.endswith("_statement") and p.type != "compound_statement")):
            stmt = p.start_point[0] + 1
        p = p.parent
    func = (p.start_point[0] + 1, p.end_point[0] + 1) if p is not None else ()
    return stmt, func


def _in(node, types):
    p = node.parent
    while p is not None:
        if p.type in types:
            return True
        p = p.parent
    return False


def _in_preproc_condition(node):
    """Inside the condition of an #if / #elif (evaluated by the preprocessor)."""
    child, p = node, node.parent
    while p is not None:
        if p.type in ("preproc_if", "preproc_elif") and p.child_by_field_name("condition") == child:
            return True
        child, p = p, p.parent
    return False


def _skip_literal(node):
    if _in(node, ("array_declarator", "enumerator", "bitfield_clause", "field_declaration_list")):
        return True
    p = node.parent
    while p is not None and p.type != "function_definition":
        if p.type == "call_expression":
            fn = p.child_by_field_name("function")
            if fn is not None and fn.text in (b"_Static_assert", b"static_assert"):
                return True
        if p.type == "initializer_list":
            if sum(1 for c in p.named_children if c.type == "number_literal") >= TABLE_MIN:
                return True
        p = p.parent
    return False


def _in_function(node):
    return _in(node, ("function_definition",)) and not _in_preproc_condition(node)


def find(path: str, src: bytes):
    """Every mutant of the C source src (file name path, for the names)."""
    tree = _PARSER.parse(src)
    out = []

    def add(node, op, start, end, orig, repl):
        stmt, func = _stmt_and_func_lines(node)
        out.append(Mutant(path, _func_name(node), op, start, end, orig, repl,
                          src.count(b"\n", 0, start) + 1, start - (src.rfind(b"\n", 0, start) + 1),
                          stmt_line=stmt, func_lines=func))

    def visit(n):
        t = n.type
        if t == "binary_expression" and _in_function(n):
            opn = n.child_by_field_name("operator")
            for kind, repl in BINARY.get(opn.type, []):
                add(n, kind, opn.start_byte, opn.end_byte, opn.type, repl)
        elif t == "assignment_expression" and _in_function(n):
            opn = n.child_by_field_name("operator")
            if opn.type in COMPOUND:
                add(n, "arithmetic", opn.start_byte, opn.end_byte, opn.type, COMPOUND[opn.type])
        elif t == "update_expression" and _in_function(n):
            opn = n.child_by_field_name("operator")
            add(n, "arithmetic", opn.start_byte, opn.end_byte, opn.type, UPDATE[opn.type])
        elif t == "unary_expression" and _in_function(n):
            opn = n.child_by_field_name("operator")
            if opn.type == "!":
                add(n, "logical", opn.start_byte, opn.end_byte, "!", "")
        elif t == "number_literal" and _in_function(n) and not _skip_literal(n):
            text = n.text.decode()
            add(n, "constant", n.start_byte, n.end_byte, text, f"({text} + 1)")
            add(n, "constant", n.start_byte, n.end_byte, text, f"({text} - 1)")
        elif t == "expression_statement" and _in_function(n) and n.named_child_count:
            text = n.text.decode()
            # (void)x; only silences a warning: deleting it changes nothing
            if not text.startswith("(void)"):
                add(n, "delete", n.start_byte, n.end_byte, " ".join(text.split()), ";")
        for c in n.children:
            visit(c)

    visit(tree.root_node)
    seen = {}
    for m in out:
        key = (m.func, m.op, m.orig, m.repl)
        m.rank = seen.get(key, 0)
        seen[key] = m.rank + 1
    return out
