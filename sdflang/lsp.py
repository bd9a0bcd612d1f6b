"""``sdflang lsp``: the language server, over standard input and output (pygls).

A protocol layer over :mod:`sdflang.language_service`, which answers from the library seam
and the catalogue; nothing here checks, analyses or formats a scene itself. Positions are
converted between the compiler's (lines and columns from 1, in characters) and the
protocol's (from 0, in the code units the client and server agreed on: UTF-16 unless the
client offers another), by the compiler's own line splitting ("\\n" only). A definition or
reference in a file the document imports is a location with that file's URI.

Each open document is checked when it is opened and at each change, and its diagnostics
(the list ``sdflang check --json`` prints) are published; the other requests read the
document's last check.
"""

from __future__ import annotations

import os
from typing import Optional

from lsprotocol import types
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path

from . import language_service as service
from .source import Span
from .version import __version__

SEVERITIES = {
    "error": types.DiagnosticSeverity.Error,
    "warning": types.DiagnosticSeverity.Warning,
    "note": types.DiagnosticSeverity.Information,
}

COMPLETION_KINDS = {
    "function": types.CompletionItemKind.Function,
    "keyword": types.CompletionItemKind.Keyword,
    "variable": types.CompletionItemKind.Variable,
    "constant": types.CompletionItemKind.Constant,
    "property": types.CompletionItemKind.Property,
    "value": types.CompletionItemKind.EnumMember,
    "module": types.CompletionItemKind.Module,
}

SYMBOL_KINDS = {
    "binding": types.SymbolKind.Variable,
    "function": types.SymbolKind.Function,
    "import": types.SymbolKind.Namespace,
    "material": types.SymbolKind.Object,
    "light": types.SymbolKind.Event,
    "setting": types.SymbolKind.Property,
    "scene": types.SymbolKind.Module,
}


class SdflangServer(LanguageServer):
    """The server, with the last check of each open document."""

    def __init__(self):
        super().__init__("sdflang", __version__, text_document_sync_kind=types.TextDocumentSyncKind.Incremental)
        self.documents: dict[str, service.Document] = {}

    def check(self, uri: str) -> service.Document:
        text_document = self.workspace.get_text_document(uri)
        document = service.open_document(text_document.source, _filename(uri))
        self.documents[uri] = document
        return document

    def document(self, uri: str) -> service.Document:
        return self.documents.get(uri) or self.check(uri)

    # --- positions ---------------------------------------------------------------------------------

    def _units(self, uri: str, line: int, column: int) -> int:
        """The client's character offset of compiler column ``column`` (from 1) on ``line`` (from 1)."""
        codec = self.workspace.get_text_document(uri).position_codec
        text = self.document(uri).source.line_text(line)
        return codec.client_num_units(text[:max(column - 1, 0)])

    def to_range(self, uri: str, span: Span) -> types.Range:
        return types.Range(
            start=types.Position(line=span.line - 1, character=self._units(uri, span.line, span.column)),
            end=types.Position(line=span.end_line - 1, character=self._units(uri, span.end_line, span.end_column)),
        )

    def location(self, uri: str, place: service.Place) -> types.Location:
        """A place in the document at ``uri`` or in a file it imports (its own URI, its lines)."""
        if place.source is self.document(uri).source:
            return types.Location(uri=uri, range=self.to_range(uri, place.span))
        codec = self.workspace.position_codec
        span, source = place.span, place.source

        def position(line: int, column: int) -> types.Position:
            return types.Position(line=line - 1, character=codec.client_num_units(source.line_text(line)[:max(column - 1, 0)]))

        return types.Location(uri=from_fs_path(os.path.abspath(source.filename)),
                              range=types.Range(start=position(span.line, span.column),
                                                end=position(span.end_line, span.end_column)))

    def from_position(self, uri: str, position: types.Position) -> tuple[int, int]:
        """The compiler's (line, column) of a client position."""
        codec = self.workspace.get_text_document(uri).position_codec
        text = self.document(uri).source.line_text(position.line + 1)
        units, column = 0, 0
        while column < len(text) and units < position.character:
            units += codec.client_num_units(text[column])
            column += 1
        return position.line + 1, column + 1

    def publish(self, uri: str, version: Optional[int]) -> None:
        document = self.check(uri)
        diagnostics = [
            types.Diagnostic(range=self.to_range(uri, d.span), message=d.message,
                             severity=SEVERITIES.get(d.severity, types.DiagnosticSeverity.Information), source="sdflang")
            for d in document.diagnostics
        ]
        self.text_document_publish_diagnostics(
            types.PublishDiagnosticsParams(uri=uri, diagnostics=diagnostics, version=version))


def _filename(uri: str) -> str:
    from pygls.uris import to_fs_path

    return to_fs_path(uri) or uri


server = SdflangServer()


@server.feature(types.TEXT_DOCUMENT_DID_OPEN)
def did_open(ls: SdflangServer, params: types.DidOpenTextDocumentParams) -> None:
    ls.publish(params.text_document.uri, params.text_document.version)


@server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
def did_change(ls: SdflangServer, params: types.DidChangeTextDocumentParams) -> None:
    ls.publish(params.text_document.uri, params.text_document.version)


@server.feature(types.TEXT_DOCUMENT_DID_SAVE)
def did_save(ls: SdflangServer, params: types.DidSaveTextDocumentParams) -> None:
    ls.publish(params.text_document.uri, None)


@server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: SdflangServer, params: types.DidCloseTextDocumentParams) -> None:
    ls.documents.pop(params.text_document.uri, None)
    ls.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=params.text_document.uri, diagnostics=[]))


@server.feature(types.TEXT_DOCUMENT_HOVER)
def hover(ls: SdflangServer, params: types.HoverParams) -> Optional[types.Hover]:
    uri = params.text_document.uri
    line, column = ls.from_position(uri, params.position)
    found = service.hover(ls.document(uri), line, column)
    if found is None:
        return None
    return types.Hover(contents=types.MarkupContent(kind=types.MarkupKind.Markdown, value=found.markdown),
                       range=ls.to_range(uri, found.span))


@server.feature(types.TEXT_DOCUMENT_COMPLETION,
                types.CompletionOptions(trigger_characters=["(", ",", ":", "@", " "]))
def completion(ls: SdflangServer, params: types.CompletionParams) -> types.CompletionList:
    uri = params.text_document.uri
    line, column = ls.from_position(uri, params.position)
    items = []
    for item in service.completion(ls.document(uri), line, column):
        items.append(types.CompletionItem(
            label=item.label,
            kind=COMPLETION_KINDS.get(item.kind, types.CompletionItemKind.Text),
            detail=item.detail,
            documentation=types.MarkupContent(kind=types.MarkupKind.Markdown, value=item.documentation)
            if item.documentation else None,
            insert_text=item.snippet or item.label,
            insert_text_format=types.InsertTextFormat.Snippet if item.snippet else types.InsertTextFormat.PlainText,
        ))
    return types.CompletionList(is_incomplete=False, items=items)


@server.feature(types.TEXT_DOCUMENT_SIGNATURE_HELP, types.SignatureHelpOptions(trigger_characters=["(", ","]))
def signature_help(ls: SdflangServer, params: types.SignatureHelpParams) -> Optional[types.SignatureHelp]:
    uri = params.text_document.uri
    line, column = ls.from_position(uri, params.position)
    found = service.signature_help(ls.document(uri), line, column)
    if found is None:
        return None
    return types.SignatureHelp(
        signatures=[types.SignatureInformation(
            label=s.label, documentation=s.documentation,
            parameters=[types.ParameterInformation(label=p) for p in s.parameters]) for s in found.signatures],
        active_signature=found.active_signature, active_parameter=found.active_parameter)


@server.feature(types.TEXT_DOCUMENT_DEFINITION)
def definition(ls: SdflangServer, params: types.DefinitionParams) -> Optional[types.Location]:
    uri = params.text_document.uri
    line, column = ls.from_position(uri, params.position)
    place = service.definition(ls.document(uri), line, column)
    return ls.location(uri, place) if place else None


@server.feature(types.TEXT_DOCUMENT_REFERENCES)
def references(ls: SdflangServer, params: types.ReferenceParams) -> list[types.Location]:
    uri = params.text_document.uri
    line, column = ls.from_position(uri, params.position)
    places = service.references(ls.document(uri), line, column, params.context.include_declaration)
    return [ls.location(uri, place) for place in places]


@server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
def document_symbols(ls: SdflangServer, params: types.DocumentSymbolParams) -> list[types.DocumentSymbol]:
    uri = params.text_document.uri
    return [types.DocumentSymbol(name=item.name, detail=item.detail, kind=SYMBOL_KINDS[item.kind],
                                 range=ls.to_range(uri, item.span), selection_range=ls.to_range(uri, item.name_span))
            for item in service.outline(ls.document(uri))]


@server.feature(types.TEXT_DOCUMENT_FORMATTING)
def formatting(ls: SdflangServer, params: types.DocumentFormattingParams) -> Optional[list[types.TextEdit]]:
    uri = params.text_document.uri
    document = ls.document(uri)
    text = service.formatted(document)
    if text is None or text == document.source.text:
        return None if text is None else []
    lines = document.source.lines()
    whole = types.Range(start=types.Position(line=0, character=0), end=types.Position(line=len(lines), character=0))
    return [types.TextEdit(range=whole, new_text=text)]


def serve_stdio() -> None:
    """Serve one client on standard input and output until it exits."""
    server.start_io()
