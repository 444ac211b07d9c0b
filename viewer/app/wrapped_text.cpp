#include "app/wrapped_text.h"

#include <QTextDocument>

#include <cmath>

namespace cryptomatte::viewer {

WrappedText::WrappedText(QWidget* parent) : QTextEdit(parent) {
    setReadOnly(true);
    setFrameShape(QFrame::NoFrame);
    setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    setWordWrapMode(QTextOption::WrapAtWordBoundaryOrAnywhere);
    setLineWrapMode(QTextEdit::WidgetWidth);
    setTextInteractionFlags(Qt::TextSelectableByMouse | Qt::TextSelectableByKeyboard);
    setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Fixed);
    viewport()->setAutoFillBackground(false);
    document()->setDocumentMargin(0);
    fit_height();
}

void WrappedText::setText(const QString& text) {
    if (text == toPlainText()) return;
    setPlainText(text);
    fit_height();
}

int WrappedText::text_height() const {
    return static_cast<int>(std::ceil(document()->size().height())) + contentsMargins().top() + contentsMargins().bottom();
}

void WrappedText::resizeEvent(QResizeEvent* event) {
    QTextEdit::resizeEvent(event);
    fit_height();
}

void WrappedText::fit_height() {
    document()->setTextWidth(viewport()->width());
    const int height = toPlainText().isEmpty() ? 0 : text_height();
    if (height != minimumHeight()) setFixedHeight(height);
}

}  // namespace cryptomatte::viewer
